/**
 * @class   vtkChainMailOutputFile
 * @brief   Write an output whole or not at all, and never over an input.
 *
 * Every file the project writes goes through this class. Open() checks the output name (a
 * regular file or a new name in a writable folder, not one of the protected inputs, compared
 * by device and inode so that symbolic and hard links count) and creates a staging folder
 * ".cmXXXXXX" beside it. The writer writes GetTemporaryPath() (the output's own file name
 * inside that folder, so that headers naming their data files, like .mhd and .nhdr, stay
 * right and names near NAME_MAX still fit). Commit() renames every file of the staging
 * folder into place, data files before headers, and removes the folder. Without Commit(),
 * the destructor, Discard(), and SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGXFSZ, SIGUSR1 and SIGUSR2
 * remove the staging folder, so a failed or interrupted run leaves the old output intact and no
 * temporary behind.
 *
 * With SetDirectory(true) the output is a folder (a DICOM series): it is created when
 * missing and the staged files move into it.
 *
 * Messages (GetLastError()) name the output as the caller gave it, never the staging name.
 */

#ifndef vtkChainMailOutputFile_h
#define vtkChainMailOutputFile_h

#include "ChainMailDeformationModule.h" // For export macro
#include "vtkObject.h"

#include <string> // For std::string
#include <vector> // For std::vector

class CHAINMAILDEFORMATION_EXPORT vtkChainMailOutputFile : public vtkObject
{
public:
  static vtkChainMailOutputFile* New();
  vtkTypeMacro(vtkChainMailOutputFile, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * A file (or folder) the output must not replace; `role` names it in the message
   * ("input", "moves file", "output"). Compared by device and inode when both exist, else by
   * canonical path (another output of the run that is not written yet).
   */
  void AddProtectedPath(const std::string& path, const std::string& role = "input");
  void ClearProtectedPaths();

  ///@{
  /** The output is a folder of files (a DICOM series). Off by default. */
  vtkSetMacro(Directory, bool);
  vtkGetMacro(Directory, bool);
  vtkBooleanMacro(Directory, bool);
  ///@}

  /**
   * Files of a Directory output whose names start with this prefix and end in `.dcm` are
   * removed on Commit() before the new ones move in (a shorter series written again must not
   * leave the old tail behind). Empty: none.
   */
  void SetReplacedPrefix(const std::string& prefix) { this->ReplacedPrefix = prefix; }

  /**
   * Check the output name without creating anything; false with `error` set (a sentence
   * fragment starting with the quoted output name). The checks Open() makes.
   */
  bool Check(const std::string& path, std::string& error) const;

  /** Check and create the staging folder. False with GetLastError() set. */
  bool Open(const std::string& path);

  /**
   * Where the writer writes: for a file output the output's file name inside the staging
   * folder, for a Directory output the staging folder itself. Empty before Open().
   */
  const std::string& GetTemporaryPath() const { return this->Temporary; }

  /** Move the staged files into place and remove the staging folder. False on error. */
  bool Commit();

  /**
   * Commit `count` outputs as one: every one is checked first (none moves when one fails,
   * all are discarded), then all move into place with those signals held back
   * (on whichever thread the kernel delivers them), so that a signal never leaves a new
   * output beside an old one. False with `error` set.
   * (Only a crash or SIGKILL between two renames can still do that: POSIX has no atomic
   * rename of two files.)
   */
  static bool CommitAll(vtkChainMailOutputFile* const* outputs, int count, std::string& error);

  /** Remove the staging folder and everything in it (done by the destructor too). */
  void Discard();

  const std::string& GetLastError() const { return this->LastError; }

  /**
   * A private scratch folder in $TMPDIR (else /tmp) that those signals remove too,
   * for files that are no output (links to a DICOM series' readable files). Empty, with
   * `error` set, on failure. RemoveScratchFolder() removes it and its files.
   */
  static std::string MakeScratchFolder(std::string& error);
  static void RemoveScratchFolder(const std::string& path);

  /**
   * Write `text` to `path` whole or not at all: Open(), the staged file, Commit(). False with
   * `error` set to the reason (empty when writing the staged file itself failed).
   */
  static bool WriteText(const std::string& path, const std::string& text, std::string& error);

  /** Quoted, control characters escaped, long names shortened: "name". */
  static std::string Quote(const std::string& text);

protected:
  vtkChainMailOutputFile();
  ~vtkChainMailOutputFile() override;

private:
  vtkChainMailOutputFile(const vtkChainMailOutputFile&) = delete;
  void operator=(const vtkChainMailOutputFile&) = delete;

  bool CheckAs(const std::string& path, bool directory, std::string& error) const;
  static bool CommitEach(vtkChainMailOutputFile* const* outputs, int count, std::string& error);
  bool Prepare();       // the checks of Commit(), nothing moved
  bool MoveIntoPlace(); // the renames of Commit()

  struct Protected
  {
    std::string Path;
    std::string Role;
  };
  std::vector<Protected> ProtectedPaths;
  bool Directory = false;
  bool CreatedDirectory = false;
  std::string ReplacedPrefix;
  std::string Final;
  std::string Staging;
  std::string Temporary;
  std::string LastError;
  int Slot = -1;
};

#endif
