#include "chainmailFiles.h"

#include "chainmailParse.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <sys/stat.h>
#include <unistd.h>

namespace chainmail
{
namespace
{
// The temporary output, for the signal handler: a fixed buffer because only
// async-signal-safe calls (unlink) may touch it there.
char PendingTemp[4096];
volatile std::sig_atomic_t HavePendingTemp = 0;

extern "C" void RemoveTempAndDie(int sig)
{
  if (HavePendingTemp)
  {
    ::unlink(PendingTemp);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

std::string Directory(const std::string& path)
{
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos)
  {
    return ".";
  }
  return slash == 0 ? "/" : path.substr(0, slash);
}
}

//------------------------------------------------------------------------------
void CheckReadableFile(const std::string& path, const char* role, bool allowEmpty)
{
  const std::string what = std::string(role) + " " + Quote(path);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    throw Failure(
      what + (errno == ENOENT ? " does not exist" : std::string(": ") + std::strerror(errno)));
  }
  if (S_ISDIR(st.st_mode))
  {
    throw Failure(what + " is a directory, not a file");
  }
  if (!S_ISREG(st.st_mode))
  {
    throw Failure(what + " is not a regular file");
  }
  // Opening and reading a byte is the real test: access() says yes to root for anything.
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw Failure("cannot open " + what + ": " + std::strerror(errno));
  }
  in.get();
  if (in.bad())
  {
    throw Failure("cannot read " + what + ": " + std::strerror(errno));
  }
  if (in.eof() && !allowEmpty)
  {
    throw Failure(what + " is empty");
  }
}

std::string Extension(const std::string& path)
{
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
  {
    return std::string();
  }
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

//------------------------------------------------------------------------------
OutputFile::OutputFile(const std::string& final)
  : Final(final)
  , Temp(final + ".tmp-" + std::to_string(::getpid()))
{
  const std::string what = "output " + Quote(final);
  if (final.empty() || final.back() == '/')
  {
    throw Failure(what + " is not a file name");
  }
  struct stat st;
  if (::stat(final.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
  {
    throw Failure(what + " is a directory");
  }
  const std::string dir = Directory(final);
  if (::stat(dir.c_str(), &st) != 0)
  {
    throw Failure(what + ": directory " + Quote(dir) +
      (errno == ENOENT ? " does not exist" : std::string(": ") + std::strerror(errno)));
  }
  if (!S_ISDIR(st.st_mode))
  {
    throw Failure(what + ": " + Quote(dir) + " is not a directory");
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
  {
    throw Failure(what + ": directory " + Quote(dir) + " is not writable");
  }
  if (this->Temp.size() >= sizeof(PendingTemp))
  {
    throw Failure(what + ": path too long");
  }
  std::memcpy(PendingTemp, this->Temp.c_str(), this->Temp.size() + 1);
  HavePendingTemp = 1;
  for (int sig : { SIGINT, SIGTERM, SIGHUP })
  {
    std::signal(sig, RemoveTempAndDie);
  }
}

OutputFile::~OutputFile()
{
  HavePendingTemp = 0;
  if (!this->Committed)
  {
    std::remove(this->Temp.c_str());
  }
}

void OutputFile::Commit()
{
  if (std::rename(this->Temp.c_str(), this->Final.c_str()) != 0)
  {
    const int err = errno;
    std::remove(this->Temp.c_str());
    throw Failure("cannot rename " + Quote(this->Temp) + " to " + Quote(this->Final) + ": " +
      std::strerror(err));
  }
  this->Committed = true;
  HavePendingTemp = 0;
}
}
