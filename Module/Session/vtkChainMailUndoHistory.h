/**
 * @class   vtkChainMailUndoHistory
 * @brief   bounded undo / redo stacks of compact ChainMail state changes
 *
 * One Record per user action (a drag, a pin change, an obstacle edit, a reset, a relaxation
 * run). A record stores only what changed: the ids of the elements whose position changed
 * with their positions before and after (as doubles: float states round-trip exactly), the
 * pins that flipped, the obstacle list before and after (the session's JSON form) when
 * obstacles changed, the tissue table before and after (its JSON) for a table edit, and the
 * severed-link bits of the elements whose links a cut (or tearing) changed. Undo
 * applies Before, redo applies After, so both are exact.
 *
 * Push() clears the redo stack (Ctrl+Z, Ctrl+Shift+Z semantics). When the records take
 * more than MaximumBytes, or there are more than MaximumSteps, the oldest are dropped.
 *
 * GUI thread only (the session owns it); it emits no events, the session does.
 */

#ifndef vtkChainMailUndoHistory_h
#define vtkChainMailUndoHistory_h

#include "ChainMailSessionModule.h" // For export macro
#include "vtkObject.h"

#include <deque>  // For std::deque
#include <string> // For std::string
#include <vector> // For std::vector

class CHAINMAILSESSION_EXPORT vtkChainMailUndoHistory : public vtkObject
{
public:
  static vtkChainMailUndoHistory* New();
  vtkTypeMacro(vtkChainMailUndoHistory, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  struct Record
  {
    std::string Label;                  // "Drag", "Pin", "Move obstacle", "Reset", "Relax", ...
    std::vector<vtkIdType> Ids;         // elements whose position changed, ascending
    std::vector<double> Before;         // 3 per id
    std::vector<double> After;          // 3 per id
    std::vector<vtkIdType> PinsFlipped; // elements whose pin changed (flipping is its own undo)
    bool HasObstacles = false;          // whether the obstacle lists below apply
    std::string ObstaclesBefore;        // JSON array, vtkChainMailSession's obstacle form
    std::string ObstaclesAfter;
    std::vector<vtkIdType> SeveredIds;        // elements whose severed-link bits changed
    std::vector<unsigned char> SeveredBefore; // their bits (vtkChainMailLattice's mask)
    std::vector<unsigned char> SeveredAfter;
    bool HasTissues = false;   // whether the tissue tables below apply (a table edit)
    std::string TissuesBefore; // the table's JSON (vtkChainMailTissueTable::ToJSON)
    std::string TissuesAfter;
    bool IsEmpty() const
    {
      return this->Ids.empty() && this->PinsFlipped.empty() && !this->HasObstacles &&
        !this->HasTissues && this->SeveredIds.empty();
    }
    size_t GetBytes() const;
  };

  /** Add a record for a new action; clears the redo stack. An empty record is ignored. */
  void Push(Record record);

  /** Move the newest undo record onto the redo stack and return it (nullptr when none). */
  const Record* Undo();
  /** Move the newest redo record back onto the undo stack and return it (nullptr when none). */
  const Record* Redo();

  bool CanUndo() const { return !this->UndoStack.empty(); }
  bool CanRedo() const { return !this->RedoStack.empty(); }
  /** Label of the step Undo() / Redo() would take; empty when none. */
  std::string GetUndoLabel() const;
  std::string GetRedoLabel() const;
  int GetNumberOfUndoSteps() const { return static_cast<int>(this->UndoStack.size()); }
  int GetNumberOfRedoSteps() const { return static_cast<int>(this->RedoStack.size()); }
  /** Records oldest first (undo) and newest-undone first (redo): for session files. */
  const std::deque<Record>& GetUndoRecords() const { return this->UndoStack; }
  const std::deque<Record>& GetRedoRecords() const { return this->RedoStack; }
  /** Replace both stacks (session files); applies the limits. */
  void SetRecords(std::deque<Record> undo, std::deque<Record> redo);

  void Clear();

  ///@{
  /** Limits: total bytes of all records (default 256 MiB) and number of undo steps (1000). */
  void SetMaximumBytes(size_t bytes);
  size_t GetMaximumBytes() const { return this->MaximumBytes; }
  void SetMaximumSteps(int steps);
  int GetMaximumSteps() const { return this->MaximumSteps; }
  ///@}

  /** Bytes held by both stacks. */
  size_t GetBytes() const { return this->Bytes; }

protected:
  vtkChainMailUndoHistory();
  ~vtkChainMailUndoHistory() override;

  void Trim();

  std::deque<Record> UndoStack; // oldest at the front
  std::deque<Record> RedoStack; // the next redo at the back
  size_t Bytes = 0;
  size_t MaximumBytes = size_t(256) << 20;
  int MaximumSteps = 1000;

private:
  vtkChainMailUndoHistory(const vtkChainMailUndoHistory&) = delete;
  void operator=(const vtkChainMailUndoHistory&) = delete;
};

#endif
