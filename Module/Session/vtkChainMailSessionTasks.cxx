// The worker-thread parts of vtkChainMailSessionTask (SKELETON).
#include "vtkChainMailSessionInternals.h"

bool vtkChainMailSessionTask::Run()
{
  this->Error = "not implemented yet";
  this->State.store(FAILED);
  return false;
}
