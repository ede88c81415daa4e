#include "vtkChainMailSessionTask.h"

#include "vtkChainMailSessionInternals.h"
#include "vtkCommand.h"
#include "vtkObjectFactory.h"

vtkStandardNewMacro(vtkChainMailSessionTask);

vtkChainMailSessionTask::vtkChainMailSessionTask()
  : Internals(new vtkInternals)
{
}

vtkChainMailSessionTask::~vtkChainMailSessionTask() = default;

const char* vtkChainMailSessionTask::GetKindName(int kind)
{
  switch (kind)
  {
    case LOAD_SCAN:
      return "Load scan";
    case LOAD_LABELS:
      return "Load labels";
    case SEGMENT:
      return "Segment";
    case BUILD:
      return "Build object";
    case OPEN_SESSION:
      return "Open session";
    case SAVE_SESSION:
      return "Save session";
    case SAVE_OBJECT:
      return "Save object";
    case SAVE_DEFORMED_SCAN:
      return "Save deformed scan";
    case SAVE_TISSUES:
      return "Save tissue table";
    case SAVE_LABELS:
      return "Save labels";
    default:
      return "None";
  }
}

void vtkChainMailSessionTask::Abort()
{
  this->AbortRequested.store(true);
}

bool vtkChainMailSessionTask::ReportProgress(double progress)
{
  this->Progress.store(progress);
  this->InvokeEvent(vtkCommand::ProgressEvent, &progress);
  return !this->AbortRequested.load();
}

void vtkChainMailSessionTask::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Kind: " << GetKindName(this->Kind) << "\n";
  os << indent << "State: " << this->GetState() << "\n";
  os << indent << "Progress: " << this->GetProgress() << "\n";
  os << indent << "Path: " << this->Path << "\n";
  os << indent << "Error: " << this->Error << "\n";
}

vtkImageData* vtkChainMailSessionTask::GetImage() const
{
  const int state = this->GetState();
  if (state != SUCCEEDED && state != COMMITTED)
  {
    return nullptr;
  }
  return this->Internals->Image;
}

const std::string& vtkChainMailSessionTask::GetWarning() const
{
  return this->Internals->Warning;
}
