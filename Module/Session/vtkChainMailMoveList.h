/**
 * @class   vtkChainMailMoveList
 * @brief   a scripted drag: the MOVES file format of the chainmail tool
 *
 * One move per line, `i j k x y z`: grab element (i, j, k) of the grid and move it to world
 * position (x, y, z). Blank lines and lines starting with '#' are skipped. The parser is the
 * chainmail tool's (same messages: "NAME:LINE: expected \"i j k x y z\", got ..."), so the
 * viewer's --play and `chainmail deform --moves` read the same files the same way.
 *
 * vtkChainMailSession::PlayMoves() applies a list through the mouse's drag code.
 */

#ifndef vtkChainMailMoveList_h
#define vtkChainMailMoveList_h

#include "ChainMailSessionModule.h" // For export macro
#include "vtkObject.h"

#include <string> // For std::string
#include <vector> // For std::vector

class CHAINMAILSESSION_EXPORT vtkChainMailMoveList : public vtkObject
{
public:
  static vtkChainMailMoveList* New();
  vtkTypeMacro(vtkChainMailMoveList, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  struct Move
  {
    int Index[3];
    double Target[3];
    int Line; // 1-based line in the file (0 for moves added in code)
  };

  ///@{
  /**
   * Read a file or parse text; on failure the list is unchanged and GetLastError() names the
   * line and the problem. `name` is used in messages.
   */
  bool ReadFile(const std::string& path);
  bool Parse(const std::string& text, const std::string& name = "moves");
  ///@}

  /** Write the list in the same format (atomically: temporary file, then rename). */
  bool WriteFile(const std::string& path) const;

  void AddMove(int i, int j, int k, double x, double y, double z);
  void RemoveAllMoves();
  int GetNumberOfMoves() const { return static_cast<int>(this->Moves.size()); }
  const Move& GetMove(int n) const { return this->Moves[n]; }

  const std::string& GetLastError() const { return this->LastError; }
  /** The `name` (file) of the last successful Parse/ReadFile, for "NAME:LINE:" messages. */
  const std::string& GetSourceName() const { return this->SourceName; }

protected:
  vtkChainMailMoveList();
  ~vtkChainMailMoveList() override;

  std::vector<Move> Moves;
  std::string SourceName;
  mutable std::string LastError;

private:
  vtkChainMailMoveList(const vtkChainMailMoveList&) = delete;
  void operator=(const vtkChainMailMoveList&) = delete;
};

#endif
