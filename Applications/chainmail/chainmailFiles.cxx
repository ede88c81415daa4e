#include "chainmailFiles.h"

#include "chainmailParse.h"

#include "vtkChainMailOutputFile.h"
#include "vtkNew.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <sys/stat.h>
#include <unistd.h>

namespace chainmail
{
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
OutputFile::OutputFile(const std::string& final, const ProtectedPaths& inputs)
  : File(vtkChainMailOutputFile::New())
{
  for (const auto& p : inputs)
  {
    this->File->AddProtectedPath(p.first, p.second);
  }
  if (!this->File->Open(final))
  {
    const std::string why = this->File->GetLastError();
    this->File->Delete();
    throw Failure(why);
  }
}

OutputFile::~OutputFile()
{
  this->File->Delete(); // discards an uncommitted output
}

const std::string& OutputFile::TempPath() const
{
  return this->File->GetTemporaryPath();
}

void OutputFile::Commit()
{
  if (!this->File->Commit())
  {
    throw Failure(this->File->GetLastError());
  }
}

void CheckOutput(const std::string& option, const std::string& path, const ProtectedPaths& inputs)
{
  vtkNew<vtkChainMailOutputFile> file;
  for (const auto& p : inputs)
  {
    file->AddProtectedPath(p.first, p.second);
  }
  std::string why;
  if (!file->Check(path, why))
  {
    throw Failure((option.empty() ? std::string("output") : option) + " " + why);
  }
}
}
