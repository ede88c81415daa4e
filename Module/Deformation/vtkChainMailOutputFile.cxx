#include "vtkChainMailOutputFile.h"

#include "vtkNew.h"
#include "vtkObjectFactory.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fstream>
#include <mutex>

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

vtkStandardNewMacro(vtkChainMailOutputFile);

namespace
{
// The staging folders alive now, for the signal handler: fixed buffers, because only
// async-signal-safe calls (open, getdents64, unlinkat, rmdir) may touch them there.
constexpr int MaxSlots = 16;
struct PendingSlot
{
  char Path[PATH_MAX];
  char CreatedDirectory[PATH_MAX]; // a Directory output folder created by Open(), or ""
  volatile std::sig_atomic_t Used;
};
PendingSlot Slots[MaxSlots];
bool HandlersInstalled = false;
// Threads claim and release slots under this lock (the session's tasks write outputs from
// worker threads while the GUI thread saves too); the signal handler never takes it.
std::mutex SlotsMutex;

// A signal that arrives during CommitAll waits for its end. Blocking it in the committing
// thread is not enough: the kernel hands a process-directed SIGTERM to any thread that does
// not block it (VTK's and ITK's worker threads), whose handler would end the process between
// two renames. A handler and a commit each announce themselves, then look at the other
// (seq_cst, so at least one sees the other): a handler that sees a commit defers to it; a
// commit that sees a handler ending the process waits for the end instead of renaming.
std::atomic<int> Committing{ 0 };
// The signals whose default action ends the process and that a user or the system sends to
// stop a run (SIGXFSZ: a file size limit reached while writing).
constexpr int EndingSignals[] = { SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGXFSZ, SIGUSR1, SIGUSR2 };
std::atomic<int> HandlersRunning{ 0 };
std::atomic<int> DeferredSignal{ 0 };
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

// Remove every entry of `path` (files only: the writers create no sub-folders), then it.
void RemoveStaging(const char* path)
{
  const int fd = ::open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0)
  {
    alignas(8) char buffer[4096];
    for (;;)
    {
      const long n = ::syscall(SYS_getdents64, fd, buffer, sizeof(buffer));
      if (n <= 0)
      {
        break;
      }
      for (long at = 0; at < n;)
      {
        // struct linux_dirent64: ino (8), off (8), reclen (2), type (1), name.
        unsigned short reclen;
        std::memcpy(&reclen, buffer + at + 16, sizeof(reclen));
        const char* name = buffer + at + 19;
        if (!(name[0] == '.' && (name[1] == 0 || (name[1] == '.' && name[2] == 0))))
        {
          ::unlinkat(fd, name, 0);
        }
        at += reclen;
      }
    }
    ::close(fd);
  }
  ::rmdir(path);
}

void CleanUpAndDie(int sig)
{
  for (PendingSlot& slot : Slots)
  {
    if (slot.Used)
    {
      RemoveStaging(slot.Path);
      if (slot.CreatedDirectory[0])
      {
        ::rmdir(slot.CreatedDirectory); // only when still empty
      }
      slot.Used = 0;
    }
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

extern "C" void vtkChainMailOutputFileOnSignal(int sig)
{
  // Recorded first: CommitAll clears Committing and then reads DeferredSignal, so a signal is
  // never lost between the two (at worst both end the process).
  DeferredSignal.store(sig);
  HandlersRunning.fetch_add(1);
  if (Committing.load() > 0)
  {
    HandlersRunning.fetch_sub(1);
    return;
  }
  CleanUpAndDie(sig);
}

void InstallHandlers()
{
  const std::lock_guard<std::mutex> lock(SlotsMutex);
  if (HandlersInstalled)
  {
    return;
  }
  HandlersInstalled = true;
  for (int sig : EndingSignals)
  {
    struct sigaction old;
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN)
    {
      continue; // nohup and friends: keep ignoring
    }
    struct sigaction action;
    std::memset(&action, 0, sizeof(action));
    action.sa_handler = vtkChainMailOutputFileOnSignal;
    sigemptyset(&action.sa_mask);
    ::sigaction(sig, &action, nullptr);
  }
}

class BlockSignals
{
public:
  BlockSignals()
  {
    sigset_t set;
    sigemptyset(&set);
    for (int sig : EndingSignals)
    {
      sigaddset(&set, sig);
    }
    ::pthread_sigmask(SIG_BLOCK, &set, &this->Saved);
  }
  ~BlockSignals() { ::pthread_sigmask(SIG_SETMASK, &this->Saved, nullptr); }
  BlockSignals(const BlockSignals&) = delete;
  BlockSignals& operator=(const BlockSignals&) = delete;

private:
  sigset_t Saved;
};

std::string Parent(const std::string& path)
{
  std::string p = path;
  while (p.size() > 1 && p.back() == '/')
  {
    p.pop_back();
  }
  const std::size_t slash = p.find_last_of('/');
  if (slash == std::string::npos)
  {
    return ".";
  }
  return slash == 0 ? "/" : p.substr(0, slash);
}

std::string BaseName(const std::string& path)
{
  std::string p = path;
  while (p.size() > 1 && p.back() == '/')
  {
    p.pop_back();
  }
  const std::size_t slash = p.find_last_of('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

// The absolute path without links, "." or "..": of the file itself when it exists, else of
// its folder plus its name (an output not written yet).
std::string Canonical(const std::string& path)
{
  char buffer[PATH_MAX];
  if (::realpath(path.c_str(), buffer))
  {
    return buffer;
  }
  // A dangling symbolic link names the file it would create (another output, perhaps).
  std::string name = path;
  for (int depth = 0; depth < 8; ++depth)
  {
    struct stat st;
    if (::lstat(name.c_str(), &st) != 0 || !S_ISLNK(st.st_mode))
    {
      break;
    }
    const ssize_t n = ::readlink(name.c_str(), buffer, sizeof(buffer) - 1);
    if (n <= 0)
    {
      break;
    }
    const std::string target(buffer, static_cast<std::size_t>(n));
    name = target[0] == '/' ? target : Parent(name) + "/" + target;
  }
  if (::realpath(Parent(name).c_str(), buffer))
  {
    return std::string(buffer) + "/" + BaseName(name);
  }
  return std::string();
}

bool EndsWith(const std::string& s, const char* suffix)
{
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// The files of `dir`, headers (.mhd, .nhdr) last so that a header never names data not yet in
// place.
std::vector<std::string> StagedFiles(const std::string& dir)
{
  std::vector<std::string> files;
  if (DIR* d = ::opendir(dir.c_str()))
  {
    while (const dirent* e = ::readdir(d))
    {
      const std::string name = e->d_name;
      if (name != "." && name != "..")
      {
        files.push_back(name);
      }
    }
    ::closedir(d);
  }
  std::sort(files.begin(), files.end());
  std::stable_partition(files.begin(), files.end(),
    [](const std::string& f) { return !EndsWith(f, ".mhd") && !EndsWith(f, ".nhdr"); });
  return files;
}
}

//------------------------------------------------------------------------------
vtkChainMailOutputFile::vtkChainMailOutputFile() = default;

vtkChainMailOutputFile::~vtkChainMailOutputFile()
{
  this->Discard();
}

std::string vtkChainMailOutputFile::Quote(const std::string& text)
{
  constexpr std::size_t MaxLength = 80;
  std::string out = "\"";
  for (std::size_t n = 0; n < text.size(); ++n)
  {
    if (n == MaxLength)
    {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(text[n]);
    // Control bytes would break the one-line message (or the terminal).
    if (c < 0x20 || c == 0x7f)
    {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
    else
    {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

void vtkChainMailOutputFile::AddProtectedPath(const std::string& path, const std::string& role)
{
  this->ProtectedPaths.push_back(Protected{ path, role });
}

void vtkChainMailOutputFile::ClearProtectedPaths()
{
  this->ProtectedPaths.clear();
}

//------------------------------------------------------------------------------
bool vtkChainMailOutputFile::Check(const std::string& path, std::string& error) const
{
  return this->CheckAs(path, this->Directory, error);
}

bool vtkChainMailOutputFile::CheckAs(
  const std::string& path, bool directory, std::string& error) const
{
  const std::string what = Quote(path);
  if (path.empty() || (!directory && path.back() == '/'))
  {
    error = what + " is not a file name";
    return false;
  }
  const std::string name = BaseName(path);
  if (name.size() > NAME_MAX)
  {
    error = what + " has a file name of " + std::to_string(name.size()) + " bytes, more than the " +
      std::to_string(NAME_MAX) + " a folder entry holds";
    return false;
  }
  struct stat st;
  const bool exists = ::stat(path.c_str(), &st) == 0;
  const int statError = errno;
  // The same file by device and inode (symbolic and hard links), or, for names not written
  // yet (another output of the run), by canonical path ("a/../b", links to a folder).
  const std::string canonical = Canonical(path);
  for (const Protected& p : this->ProtectedPaths)
  {
    struct stat in;
    const bool protectedExists = ::stat(p.Path.c_str(), &in) == 0;
    const bool same = exists && protectedExists
      ? in.st_dev == st.st_dev && in.st_ino == st.st_ino
      : !canonical.empty() && canonical == Canonical(p.Path);
    if (same)
    {
      error = what + " is the " + p.Role + " " + Quote(p.Path) +
        (p.Path == path ? "" : " (the same file through a link or another spelling)") +
        "; it would be overwritten, choose another output name";
      return false;
    }
  }
  errno = statError;
  if (exists)
  {
    if (directory)
    {
      if (!S_ISDIR(st.st_mode))
      {
        error = what + " exists and is not a folder";
        return false;
      }
    }
    else if (S_ISDIR(st.st_mode))
    {
      error = what + " is a directory";
      return false;
    }
    else if (!S_ISREG(st.st_mode))
    {
      error = what +
        " exists and is not a regular file (a device, FIFO or socket); only "
        "regular files are replaced";
      return false;
    }
  }
  else if (errno != ENOENT)
  {
    error = what + ": " + std::strerror(errno);
    return false;
  }
  const std::string dir = directory && exists ? path : Parent(path);
  if (::stat(dir.c_str(), &st) != 0)
  {
    error = what + ": directory " + Quote(dir) +
      (errno == ENOENT ? " does not exist" : std::string(": ") + std::strerror(errno));
    return false;
  }
  if (!S_ISDIR(st.st_mode))
  {
    error = what + ": " + Quote(dir) + " is not a directory";
    return false;
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
  {
    error = what + ": directory " + Quote(dir) + " is not writable";
    return false;
  }
  return true;
}

bool vtkChainMailOutputFile::Open(const std::string& path)
{
  this->Discard();
  this->LastError.clear();
  std::string why;
  if (!this->Check(path, why))
  {
    this->LastError = "output " + why;
    return false;
  }
  // Signals wait while a folder exists but its slot is not yet marked: no window in which an
  // interrupt would leave it behind.
  InstallHandlers();
  const BlockSignals block;
  this->Final = path;
  this->CreatedDirectory = false;
  std::string folder = Parent(path);
  if (this->Directory)
  {
    folder = path;
    struct stat st;
    if (::stat(path.c_str(), &st) != 0)
    {
      if (::mkdir(path.c_str(), 0777) != 0)
      {
        this->LastError =
          "output " + Quote(path) + ": cannot create the folder: " + std::strerror(errno);
        return false;
      }
      this->CreatedDirectory = true;
    }
  }
  std::string pattern = folder + "/.cmXXXXXX";
  if (pattern.size() >= PATH_MAX)
  {
    this->LastError = "output " + Quote(path) + ": the path is too long";
    return false;
  }
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  const std::lock_guard<std::mutex> lock(SlotsMutex);
  int slot = -1;
  for (int s = 0; s < MaxSlots; ++s)
  {
    if (!Slots[s].Used)
    {
      slot = s;
      break;
    }
  }
  if (slot < 0 || !::mkdtemp(buffer.data()))
  {
    const std::string reason = slot < 0 ? "too many outputs open at once" : std::strerror(errno);
    this->LastError =
      "output " + Quote(path) + ": cannot create a file in " + Quote(folder) + ": " + reason;
    if (this->CreatedDirectory)
    {
      ::rmdir(path.c_str());
    }
    return false;
  }
  this->Staging = buffer.data();
  this->Temporary = this->Directory ? this->Staging : this->Staging + "/" + BaseName(path);
  // The slot is filled before it is marked used: the handler may run at any time.
  std::memcpy(Slots[slot].Path, this->Staging.c_str(), this->Staging.size() + 1);
  Slots[slot].CreatedDirectory[0] = 0;
  if (this->CreatedDirectory && path.size() < PATH_MAX)
  {
    std::memcpy(Slots[slot].CreatedDirectory, path.c_str(), path.size() + 1);
  }
  Slots[slot].Used = 1;
  this->Slot = slot;
  return true;
}

void vtkChainMailOutputFile::Discard()
{
  const BlockSignals block; // the handler sees the slot until the folder is gone
  if (this->Slot >= 0)
  {
    const std::lock_guard<std::mutex> lock(SlotsMutex);
    Slots[this->Slot].Used = 0;
    this->Slot = -1;
  }
  if (!this->Staging.empty())
  {
    RemoveStaging(this->Staging.c_str());
    if (this->CreatedDirectory)
    {
      ::rmdir(this->Final.c_str());
    }
  }
  this->Staging.clear();
  this->Temporary.clear();
  this->CreatedDirectory = false;
}

bool vtkChainMailOutputFile::WriteText(
  const std::string& path, const std::string& text, std::string& error)
{
  vtkNew<vtkChainMailOutputFile> output;
  if (!output->Open(path))
  {
    error = output->GetLastError();
    return false;
  }
  {
    std::ofstream out(output->GetTemporaryPath(), std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush())
    {
      error.clear();
      return false; // the output discards the temporary
    }
  }
  if (!output->Commit())
  {
    error = output->GetLastError();
    return false;
  }
  return true;
}

bool vtkChainMailOutputFile::Commit()
{
  std::string error;
  vtkChainMailOutputFile* self[] = { this };
  return CommitAll(self, 1, error);
}

bool vtkChainMailOutputFile::CommitAll(
  vtkChainMailOutputFile* const* outputs, int count, std::string& error)
{
  // Signals wait until every output is in place: an interrupt cannot leave one new output
  // beside an old one (or a .mhd without its data file).
  bool ok = true;
  {
    const BlockSignals block;
    Committing.fetch_add(1);
    while (HandlersRunning.load() > 0)
    {
      ::sched_yield(); // a handler is removing the staged files and ending the process
    }
    ok = CommitEach(outputs, count, error);
    Committing.fetch_sub(1);
  }
  const int deferred = DeferredSignal.load();
  if (deferred != 0 && Committing.load() == 0)
  {
    CleanUpAndDie(deferred);
  }
  return ok;
}

bool vtkChainMailOutputFile::CommitEach(
  vtkChainMailOutputFile* const* outputs, int count, std::string& error)
{
  error.clear();
  bool ok = true;
  for (int n = 0; n < count && ok; ++n)
  {
    ok = outputs[n]->Prepare();
    error = outputs[n]->LastError;
  }
  for (int n = 0; n < count && ok; ++n)
  {
    ok = outputs[n]->MoveIntoPlace();
    error = outputs[n]->LastError;
  }
  if (!ok)
  {
    for (int n = 0; n < count; ++n)
    {
      outputs[n]->Discard();
    }
  }
  return ok;
}

bool vtkChainMailOutputFile::Prepare()
{
  this->LastError.clear();
  if (this->Staging.empty())
  {
    this->LastError = "output " + Quote(this->Final) + ": nothing to commit (not open)";
    return false;
  }
  const std::string destination = this->Directory ? this->Final : Parent(this->Final);
  const std::vector<std::string> files = StagedFiles(this->Staging);
  if (files.empty())
  {
    this->LastError = "output " + Quote(this->Final) + ": the writer wrote nothing";
    this->Discard();
    return false;
  }
  // Every file about to be replaced is checked again (a .mhd brings its .raw): regular files
  // only, never a protected input.
  for (const std::string& file : files)
  {
    const std::string target = destination + "/" + file;
    struct stat st;
    if (::stat(target.c_str(), &st) != 0)
    {
      continue;
    }
    std::string why;
    if (!this->CheckAs(target, false, why))
    {
      this->LastError = "output " + Quote(this->Final) + ": its file " + why;
      this->Discard();
      return false;
    }
  }
  return true;
}

bool vtkChainMailOutputFile::MoveIntoPlace()
{
  const std::string destination = this->Directory ? this->Final : Parent(this->Final);
  const std::vector<std::string> files = StagedFiles(this->Staging);
  if (this->Directory && !this->ReplacedPrefix.empty())
  {
    if (DIR* d = ::opendir(destination.c_str()))
    {
      std::vector<std::string> old;
      while (const dirent* e = ::readdir(d))
      {
        const std::string name = e->d_name;
        if (name.compare(0, this->ReplacedPrefix.size(), this->ReplacedPrefix) == 0 &&
          EndsWith(name, ".dcm"))
        {
          old.push_back(destination + "/" + name);
        }
      }
      ::closedir(d);
      for (const std::string& f : old)
      {
        struct stat st;
        if (::lstat(f.c_str(), &st) == 0 && S_ISREG(st.st_mode))
        {
          ::unlink(f.c_str());
        }
      }
    }
  }
  for (const std::string& file : files)
  {
    const std::string from = this->Staging + "/" + file;
    const std::string to = destination + "/" + file;
    if (std::rename(from.c_str(), to.c_str()) != 0)
    {
      this->LastError = "cannot write output " + Quote(this->Final) + ": " + std::strerror(errno);
      this->Discard();
      return false;
    }
  }
  // Everything moved: what remains is the empty staging folder.
  this->CreatedDirectory = false;
  this->Discard();
  return true;
}

//------------------------------------------------------------------------------
std::string vtkChainMailOutputFile::MakeScratchFolder(std::string& error)
{
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/chainmail-XXXXXX";
  if (pattern.size() >= PATH_MAX)
  {
    error = "the temporary folder's path is too long";
    return std::string();
  }
  InstallHandlers();
  const BlockSignals block;
  const std::lock_guard<std::mutex> lock(SlotsMutex);
  int slot = -1;
  for (int n = 0; n < MaxSlots && slot < 0; ++n)
  {
    slot = Slots[n].Used ? -1 : n;
  }
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (slot < 0 || !::mkdtemp(buffer.data()))
  {
    error = "cannot create a temporary folder in " + Quote(pattern.substr(0, pattern.size() - 17)) +
      ": " + (slot < 0 ? "too many open" : std::strerror(errno));
    return std::string();
  }
  std::memcpy(Slots[slot].Path, buffer.data(), buffer.size());
  Slots[slot].CreatedDirectory[0] = 0;
  Slots[slot].Used = 1;
  return buffer.data();
}

void vtkChainMailOutputFile::RemoveScratchFolder(const std::string& path)
{
  if (path.empty())
  {
    return;
  }
  const BlockSignals block;
  RemoveStaging(path.c_str());
  const std::lock_guard<std::mutex> lock(SlotsMutex);
  for (PendingSlot& slot : Slots)
  {
    if (slot.Used && path == slot.Path)
    {
      slot.Used = 0;
    }
  }
}

//------------------------------------------------------------------------------
void vtkChainMailOutputFile::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Directory: " << this->Directory << "\n";
  os << indent << "Output: " << this->Final << "\n";
  os << indent << "Staging: " << this->Staging << "\n";
  os << indent << "ProtectedPaths: " << this->ProtectedPaths.size() << "\n";
  os << indent << "LastError: " << this->LastError << "\n";
}
