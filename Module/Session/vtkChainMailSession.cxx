#include "vtkChainMailSession.h"

#include "vtkChainMailMoveList.h"
#include "vtkChainMailSessionInternals.h"
#include "vtkObjectFactory.h"

// SKELETON: the API is published; the implementation lands in the next commits.

vtkStandardNewMacro(vtkChainMailSession);

vtkChainMailSession::vtkChainMailSession()
  : Internals(new vtkInternals)
{
}

vtkChainMailSession::~vtkChainMailSession() = default;

bool vtkChainMailSession::Fail(const std::string& message)
{
  this->LastError = message;
  vtkErrorMacro(<< message);
  this->InvokeEvent(vtkCommand::ErrorEvent, const_cast<char*>(message.c_str()));
  return false;
}

namespace
{
const char* const NotYet = "not implemented yet";
}

bool vtkChainMailSession::RunAndCommit(vtkChainMailSessionTask* task)
{
  if (!task)
  {
    return false;
  }
  task->Run();
  const bool ok = this->Commit(task);
  task->Delete();
  return ok;
}

vtkChainMailSessionTask* vtkChainMailSession::NewLoadScanTask(
  const std::string&, const std::string&)
{
  return nullptr;
}
vtkChainMailSessionTask* vtkChainMailSession::NewLoadLabelsTask(const std::string&)
{
  return nullptr;
}
bool vtkChainMailSession::LoadScan(const std::string&, const std::string&)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::LoadLabels(const std::string&)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::ListSeries(
  const std::string&, std::vector<std::string>&, std::string& why)
{
  why = NotYet;
  return false;
}
bool vtkChainMailSession::IsReadableImagePath(const std::string&)
{
  return false;
}
vtkImageData* vtkChainMailSession::GetScan() const
{
  return this->Internals->Scan;
}
vtkImageData* vtkChainMailSession::GetLabels() const
{
  return this->Internals->Labels;
}
void vtkChainMailSession::GetScanRange(double range[2]) const
{
  range[0] = range[1] = 0.0;
}
std::vector<std::pair<int, vtkIdType>> vtkChainMailSession::GetLabelCounts() const
{
  return {};
}
void vtkChainMailSession::SetSegmentationSettings(const SegmentationSettings& s)
{
  this->Segmentation = s;
  this->Modified();
}
vtkChainMailSessionTask* vtkChainMailSession::NewSegmentTask()
{
  return nullptr;
}
bool vtkChainMailSession::Segment()
{
  return this->Fail(NotYet);
}
vtkChainMailTissueTable* vtkChainMailSession::GetTissueTable() const
{
  return this->Internals->Tissues;
}
bool vtkChainMailSession::SetTissue(const vtkChainMailTissueTable::Tissue&, bool)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::RemoveTissue(int)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::LoadTissueTable(const std::string&, bool)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::ImportITKSnapLabels(const std::string&)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::SaveTissueTable(const std::string&, bool)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::ExportITKSnapLabels(const std::string&, bool)
{
  return this->Fail(NotYet);
}
vtkLookupTable* vtkChainMailSession::GetTissueLookupTable() const
{
  return this->Internals->Lookup;
}
void vtkChainMailSession::SetBuildSettings(const BuildSettings& s)
{
  this->Build_ = s;
  this->Modified();
}
vtkChainMailSessionTask* vtkChainMailSession::NewBuildTask()
{
  return nullptr;
}
bool vtkChainMailSession::BuildObject()
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::HasObject() const
{
  return this->Internals->Filter != nullptr;
}
vtkIdType vtkChainMailSession::GetNumberOfElements() const
{
  return 0;
}
void vtkChainMailSession::GetDimensions(int dims[3]) const
{
  dims[0] = dims[1] = dims[2] = 0;
}
vtkStructuredGrid* vtkChainMailSession::GetRestGrid() const
{
  return this->Internals->Rest;
}
vtkChainMailFilter* vtkChainMailSession::GetFilter() const
{
  return this->Internals->Filter;
}
vtkStructuredGrid* vtkChainMailSession::GetDeformedGrid() const
{
  return nullptr;
}
vtkChainMailDeformedImage* vtkChainMailSession::GetDeformedImage() const
{
  return this->Internals->Deformed;
}
bool vtkChainMailSession::BeginDrag(int, int, int)
{
  return this->Fail(NotYet);
}
double vtkChainMailSession::DragTo(double, double, double)
{
  this->Fail(NotYet);
  return -1.0;
}
void vtkChainMailSession::EndDrag()
{
}
void vtkChainMailSession::GetDragElement(int ijk[3]) const
{
  for (int a = 0; a < 3; ++a)
    ijk[a] = this->DragElement[a];
}
int vtkChainMailSession::PlayMoves(vtkChainMailMoveList*, int)
{
  this->Fail(NotYet);
  return 0;
}
bool vtkChainMailSession::PlayMovesFile(const std::string&, int)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::SetPinned(int, int, int, bool)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::TogglePin(int, int, int)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::IsPinned(int, int, int) const
{
  return false;
}
void vtkChainMailSession::ClearPins()
{
}
vtkIdType vtkChainMailSession::GetNumberOfPinned() const
{
  return 0;
}
vtkUnsignedCharArray* vtkChainMailSession::GetPinnedMask() const
{
  return this->Internals->Pins;
}
int vtkChainMailSession::AddObstacle(const Obstacle&)
{
  this->Fail(NotYet);
  return -1;
}
bool vtkChainMailSession::SetObstacle(int, const Obstacle&)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::RemoveObstacle(int)
{
  return this->Fail(NotYet);
}
void vtkChainMailSession::RemoveAllObstacles()
{
}
vtkImplicitFunction* vtkChainMailSession::GetObstacleFunction(int) const
{
  return nullptr;
}
void vtkChainMailSession::SetRelaxationPlaying(bool playing)
{
  this->RelaxationPlaying = playing;
  this->Modified();
}
int vtkChainMailSession::RelaxStep(double)
{
  return 0;
}
bool vtkChainMailSession::IsAtRest() const
{
  return true;
}
int vtkChainMailSession::Relax(int)
{
  return 0;
}
bool vtkChainMailSession::Undo()
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::Redo()
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::CanUndo() const
{
  return this->Internals->History->CanUndo();
}
bool vtkChainMailSession::CanRedo() const
{
  return this->Internals->History->CanRedo();
}
std::string vtkChainMailSession::GetUndoLabel() const
{
  return this->Internals->History->GetUndoLabel();
}
std::string vtkChainMailSession::GetRedoLabel() const
{
  return this->Internals->History->GetRedoLabel();
}
bool vtkChainMailSession::ResetToRest()
{
  return this->Fail(NotYet);
}
vtkChainMailUndoHistory* vtkChainMailSession::GetHistory() const
{
  return this->Internals->History;
}
vtkChainMailSessionTask* vtkChainMailSession::NewSaveSessionTask(const std::string&, bool)
{
  return nullptr;
}
bool vtkChainMailSession::SaveSession(const std::string&, bool)
{
  return this->Fail(NotYet);
}
vtkChainMailSessionTask* vtkChainMailSession::NewOpenSessionTask(const std::string&)
{
  return nullptr;
}
bool vtkChainMailSession::OpenSession(const std::string&)
{
  return this->Fail(NotYet);
}
vtkChainMailSessionTask* vtkChainMailSession::NewSaveObjectTask(const std::string&, bool)
{
  return nullptr;
}
bool vtkChainMailSession::SaveObject(const std::string&, bool)
{
  return this->Fail(NotYet);
}
vtkChainMailSessionTask* vtkChainMailSession::NewSaveDeformedScanTask(const std::string&, bool)
{
  return nullptr;
}
bool vtkChainMailSession::SaveDeformedScan(const std::string&, bool)
{
  return this->Fail(NotYet);
}
vtkChainMailSessionTask* vtkChainMailSession::NewSaveLabelsTask(const std::string&, bool)
{
  return nullptr;
}
bool vtkChainMailSession::SaveLabels(const std::string&, bool)
{
  return this->Fail(NotYet);
}
bool vtkChainMailSession::IsInputFile(const std::string&) const
{
  return false;
}
bool vtkChainMailSession::Commit(vtkChainMailSessionTask*)
{
  return this->Fail(NotYet);
}
vtkChainMailRecentFiles* vtkChainMailSession::GetRecentFiles() const
{
  return this->Internals->Recent;
}
bool vtkChainMailSession::FindDefaultDataset(
  std::string&, std::string&, std::string&, std::string& why)
{
  why = NotYet;
  return false;
}
bool vtkChainMailSession::LoadDefaultDataset(int)
{
  return this->Fail(NotYet);
}

void vtkChainMailSession::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ScanPath: " << this->ScanPath << "\n";
}
