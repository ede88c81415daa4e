// File-system checks and the write-then-rename output of the chainmail tool.

#ifndef chainmailFiles_h
#define chainmailFiles_h

#include <string>

namespace chainmail
{
// Throw Failure unless `path` is an existing, readable regular file (non-empty unless
// `allowEmpty`). `role` names it in the message ("input file", "moves file").
void CheckReadableFile(const std::string& path, const char* role, bool allowEmpty);

// Lowercase extension of `path` with its dot (".vts"), empty when there is none.
std::string Extension(const std::string& path);

/**
 * The output goes to "<final>.tmp-<pid>" and is renamed over `final` only on Commit(), so a
 * failed or interrupted run never leaves a partial output: the destructor, and SIGINT /
 * SIGTERM / SIGHUP, remove the temporary file. One instance at a time.
 */
class OutputFile
{
public:
  // Throws Failure when `final` cannot be written: missing or unwritable directory, or an
  // existing directory of that name. Creates nothing yet.
  explicit OutputFile(const std::string& final);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::string& TempPath() const { return this->Temp; }
  // Rename the temporary file over the final path; throws Failure (temp removed) on error.
  void Commit();

private:
  std::string Final;
  std::string Temp;
  bool Committed = false;
};
}

#endif
