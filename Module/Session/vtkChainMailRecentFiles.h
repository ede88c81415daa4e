/**
 * @class   vtkChainMailRecentFiles
 * @brief   the recent-files list: newest first, no duplicates, capped
 *
 * Add() puts a path at the front (made absolute and lexically normal, so "a/../b.nii" and
 * "b.nii" are one entry), removing an older entry of the same file and the oldest entries
 * beyond MaximumNumberOfFiles. Each entry has a kind (scan, labels, tissues, session) so the
 * GUI can reopen it the right way. Persistence is the GUI's (QSettings): ToText() /
 * FromText() give one "KIND<TAB>PATH" line per entry. RemoveMissing() drops files that no
 * longer exist. GUI thread only.
 */

#ifndef vtkChainMailRecentFiles_h
#define vtkChainMailRecentFiles_h

#include "ChainMailSessionModule.h" // For export macro
#include "vtkObject.h"

#include <string> // For std::string
#include <vector> // For std::vector

class CHAINMAILSESSION_EXPORT vtkChainMailRecentFiles : public vtkObject
{
public:
  static vtkChainMailRecentFiles* New();
  vtkTypeMacro(vtkChainMailRecentFiles, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Kinds
  {
    SCAN = 0,
    LABELS,
    TISSUES,
    SESSION
  };
  static const char* GetKindName(int kind); // "scan", "labels", "tissues", "session"

  struct Entry
  {
    std::string Path;
    int Kind = SCAN;
  };

  /** Put `path` first (see above). An empty path is ignored. */
  void Add(const std::string& path, int kind = SCAN);
  bool Remove(const std::string& path);
  void Clear();
  /** Drop entries whose file or folder no longer exists; returns how many. */
  int RemoveMissing();

  int GetNumberOfFiles() const { return static_cast<int>(this->Entries.size()); }
  const Entry& GetEntry(int n) const { return this->Entries[n]; }
  const std::string& GetFile(int n) const { return this->Entries[n].Path; }

  ///@{
  /** The cap (>= 1; default 10). Lowering it drops the oldest entries. */
  void SetMaximumNumberOfFiles(int n);
  int GetMaximumNumberOfFiles() const { return this->MaximumNumberOfFiles; }
  ///@}

  ///@{
  /** One "KIND\tPATH" line per entry, newest first; FromText skips lines it cannot read. */
  std::string ToText() const;
  void FromText(const std::string& text);
  ///@}

  /** The form Add() stores: absolute and lexically normal. */
  static std::string NormalizePath(const std::string& path);

protected:
  vtkChainMailRecentFiles();
  ~vtkChainMailRecentFiles() override;

  std::vector<Entry> Entries;
  int MaximumNumberOfFiles = 10;

private:
  vtkChainMailRecentFiles(const vtkChainMailRecentFiles&) = delete;
  void operator=(const vtkChainMailRecentFiles&) = delete;
};

#endif
