// File-system checks and the write-then-rename output of the chainmail tool.

#ifndef chainmailFiles_h
#define chainmailFiles_h

#include <string>
#include <utility>
#include <vector>

class vtkChainMailOutputFile;

namespace chainmail
{
// Throw Failure unless `path` is an existing, readable regular file (non-empty unless
// `allowEmpty`). `role` names it in the message ("input file", "moves file").
void CheckReadableFile(const std::string& path, const char* role, bool allowEmpty);

// A VTK XML file with raw appended data (what chainmail writes): every array's block lies
// inside the file, holds what its Extent needs, and claims no more than its compressor can
// expand to; the points fit in physical memory. VTK's reader reads past a short last block.
// Throws Failure.
void CheckAppendedData(const std::string& path);

// Lowercase extension of `path` with its dot (".vts"), empty when there is none.
std::string Extension(const std::string& path);

// Files an output must not replace: (path, role) pairs, role as in "the moves file".
using ProtectedPaths = std::vector<std::pair<std::string, std::string>>;

/**
 * An output written whole or not at all (vtkChainMailOutputFile): the writer writes
 * TempPath(), Commit() renames it over `final`. Without Commit(), the destructor (and
 * SIGINT / SIGTERM / SIGHUP) remove the temporary. Throws Failure when `final` cannot or must
 * not be written: missing or unwritable folder, a directory or non-regular file of that
 * name, or one of `inputs` (also through links).
 */
class OutputFile
{
public:
  explicit OutputFile(const std::string& final, const ProtectedPaths& inputs = {});
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::string& TempPath() const;
  // Rename the temporary file over the final path; throws Failure (temp removed) on error.
  void Commit();
  // Commit `a` and `b` as one (vtkChainMailOutputFile::CommitAll): both or neither.
  static void CommitTogether(OutputFile& a, OutputFile& b);
  vtkChainMailOutputFile* Get() const { return this->File; }

private:
  vtkChainMailOutputFile* File;
};

// Throw Failure when `path` may not be written (OutputFile's checks, nothing created).
void CheckOutput(const std::string& option, const std::string& path, const ProtectedPaths& inputs);
}

#endif
