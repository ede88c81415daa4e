#include "vtkChainMailUndoHistory.h"

#include "vtkObjectFactory.h"

#include <algorithm>

vtkStandardNewMacro(vtkChainMailUndoHistory);

vtkChainMailUndoHistory::vtkChainMailUndoHistory() = default;
vtkChainMailUndoHistory::~vtkChainMailUndoHistory() = default;

size_t vtkChainMailUndoHistory::Record::GetBytes() const
{
  return sizeof(Record) + this->Label.size() + this->Ids.size() * sizeof(vtkIdType) +
    (this->Before.size() + this->After.size()) * sizeof(double) +
    this->PinsFlipped.size() * sizeof(vtkIdType) + this->ObstaclesBefore.size() +
    this->ObstaclesAfter.size() + this->TissuesBefore.size() + this->TissuesAfter.size() +
    this->SeveredIds.size() * (sizeof(vtkIdType) + 2);
}

void vtkChainMailUndoHistory::Push(Record record)
{
  if (record.IsEmpty())
  {
    return;
  }
  for (const Record& r : this->RedoStack)
  {
    this->Bytes -= r.GetBytes();
  }
  this->RedoStack.clear();
  this->Bytes += record.GetBytes();
  this->UndoStack.push_back(std::move(record));
  this->Trim();
  this->Modified();
}

const vtkChainMailUndoHistory::Record* vtkChainMailUndoHistory::Undo()
{
  if (this->UndoStack.empty())
  {
    return nullptr;
  }
  this->RedoStack.push_back(std::move(this->UndoStack.back()));
  this->UndoStack.pop_back();
  this->Modified();
  return &this->RedoStack.back();
}

const vtkChainMailUndoHistory::Record* vtkChainMailUndoHistory::Redo()
{
  if (this->RedoStack.empty())
  {
    return nullptr;
  }
  this->UndoStack.push_back(std::move(this->RedoStack.back()));
  this->RedoStack.pop_back();
  this->Modified();
  return &this->UndoStack.back();
}

std::string vtkChainMailUndoHistory::GetUndoLabel() const
{
  return this->UndoStack.empty() ? std::string() : this->UndoStack.back().Label;
}

std::string vtkChainMailUndoHistory::GetRedoLabel() const
{
  return this->RedoStack.empty() ? std::string() : this->RedoStack.back().Label;
}

void vtkChainMailUndoHistory::SetRecords(std::deque<Record> undo, std::deque<Record> redo)
{
  this->UndoStack = std::move(undo);
  this->RedoStack = std::move(redo);
  this->Bytes = 0;
  for (const auto* stack : { &this->UndoStack, &this->RedoStack })
  {
    for (const Record& r : *stack)
    {
      this->Bytes += r.GetBytes();
    }
  }
  this->Trim();
  this->Modified();
}

void vtkChainMailUndoHistory::Clear()
{
  if (this->UndoStack.empty() && this->RedoStack.empty())
  {
    return;
  }
  this->UndoStack.clear();
  this->RedoStack.clear();
  this->Bytes = 0;
  this->Modified();
}

void vtkChainMailUndoHistory::SetMaximumBytes(size_t bytes)
{
  this->MaximumBytes = bytes;
  this->Trim();
  this->Modified();
}

void vtkChainMailUndoHistory::SetMaximumSteps(int steps)
{
  this->MaximumSteps = std::max(0, steps);
  this->Trim();
  this->Modified();
}

void vtkChainMailUndoHistory::Trim()
{
  // The oldest steps go first; redo steps (newer than every undo step's future) only when no
  // undo step is left, since dropping the oldest undo keeps the rest consistent.
  while (!this->UndoStack.empty() &&
    (this->Bytes > this->MaximumBytes ||
      static_cast<int>(this->UndoStack.size()) > this->MaximumSteps))
  {
    this->Bytes -= this->UndoStack.front().GetBytes();
    this->UndoStack.pop_front();
  }
  while (!this->RedoStack.empty() && this->Bytes > this->MaximumBytes)
  {
    // The farthest redo is at the front.
    this->Bytes -= this->RedoStack.front().GetBytes();
    this->RedoStack.pop_front();
  }
}

void vtkChainMailUndoHistory::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "UndoSteps: " << this->UndoStack.size() << "\n";
  os << indent << "RedoSteps: " << this->RedoStack.size() << "\n";
  os << indent << "Bytes: " << this->Bytes << "\n";
  os << indent << "MaximumBytes: " << this->MaximumBytes << "\n";
  os << indent << "MaximumSteps: " << this->MaximumSteps << "\n";
}
