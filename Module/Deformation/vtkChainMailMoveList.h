/**
 * @class   vtkChainMailMoveList
 * @brief   a scripted drag: the MOVES file format, read the same way everywhere
 *
 * The one parser of MOVES files: `chainmail deform --moves`, the viewer's --play
 * (vtkChainMailSession::PlayMoves) and the fuzzer all read a file through this class, so a
 * file means the same thing to each of them.
 *
 * Grammar, one entry per line, fields separated by spaces or tabs:
 *
 *     i j k x y z                                   a move (MOVE)
 *     cut ax ay az bx by bz cx cy cz dx dy dz       a cut (CUT)
 *
 * - A move grabs element (i, j, k) of the grid (decimal integers) and moves it to world
 *   position (x, y, z).
 * - A cut sweeps the blade, the segment from a to b, to the segment from c to d (world
 *   coordinates); the list only parses it, the caller executes it (issue 13).
 * - Numbers are decimal (`1`, `-2.5`, `7e-1`); hexadecimal (`0x10`, `0x1p4`) is refused, and
 *   so are `inf` and `nan` (a coordinate must be finite).
 * - A line that is empty or only blanks, or whose first non-blank character is '#', is
 *   skipped. A '#' after the fields is not a comment: the line is malformed.
 * - Line ends may be LF or CRLF. Lines longer than 4096 characters are refused.
 *
 * Errors name the line: "NAME:LINE: expected \"i j k x y z\", got \"...\"".
 */

#ifndef vtkChainMailMoveList_h
#define vtkChainMailMoveList_h

#include "ChainMailDeformationModule.h" // For export macro
#include "vtkObject.h"

#include <string> // For std::string
#include <vector> // For std::vector

class CHAINMAILDEFORMATION_EXPORT vtkChainMailMoveList : public vtkObject
{
public:
  static vtkChainMailMoveList* New();
  vtkTypeMacro(vtkChainMailMoveList, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /** What a line of the file is. */
  enum EntryKind
  {
    MOVE = 0,
    CUT = 1
  };

  /** One line of the file; Kind says which of the fields hold it. */
  struct Entry
  {
    int Kind = MOVE;
    int Line = 0;                   // 1-based line in the file (0 for entries added in code)
    int Index[3] = { 0, 0, 0 };     // MOVE: the grabbed element (i, j, k)
    double Target[3] = { 0, 0, 0 }; // MOVE: its world target (x, y, z)
    double Blade[12] = {};          // CUT: a, b, c, d (x y z each), segment ab swept to cd
  };

  ///@{
  /**
   * Read a file or parse text; on failure the list is unchanged and GetLastError() names the
   * line and the problem. `name` is used in messages ("NAME:LINE: ...").
   */
  bool ReadFile(const std::string& path);
  bool Parse(const std::string& text, const std::string& name = "moves");
  ///@}

  /** Write the list in the same format (whole or not at all: vtkChainMailOutputFile). */
  bool WriteFile(const std::string& path) const;

  void AddMove(int i, int j, int k, double x, double y, double z);
  /** A cut: blade a, b, c, d as in the file (12 numbers). */
  void AddCut(const double blade[12]);
  void RemoveAllEntries();

  /** Lines of every kind, in file order (moves and cuts interleave). */
  int GetNumberOfEntries() const { return static_cast<int>(this->Entries.size()); }
  const Entry& GetEntry(int n) const { return this->Entries[n]; }
  /** How many entries are of `kind`. */
  int GetNumberOfEntries(int kind) const;

  const std::string& GetLastError() const { return this->LastError; }
  /** The line of the last parse error, 0 when the error was not about a line (or none). */
  int GetLastErrorLine() const { return this->LastErrorLine; }
  /** The `name` (file) of the last successful Parse/ReadFile, for "NAME:LINE:" messages. */
  const std::string& GetSourceName() const { return this->SourceName; }

protected:
  vtkChainMailMoveList();
  ~vtkChainMailMoveList() override;

  std::vector<Entry> Entries;
  std::string SourceName;
  mutable std::string LastError;
  int LastErrorLine = 0;

private:
  vtkChainMailMoveList(const vtkChainMailMoveList&) = delete;
  void operator=(const vtkChainMailMoveList&) = delete;
};

#endif
