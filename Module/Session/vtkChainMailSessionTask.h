/**
 * @class   vtkChainMailSessionTask
 * @brief   one long operation of a vtkChainMailSession, split for a worker thread
 *
 * Loading a scan, segmenting, building the object, opening and saving run in three steps so
 * that the GUI thread never does more than a cheap call:
 *
 * 1. GUI thread: `vtkChainMailSession::New...Task()` makes the task. It takes what it needs
 *    from the session (settings, references to the session's images, which the session never
 *    modifies in place, and for saves a copy of the deformation state), so the session stays
 *    free to use while the task runs.
 * 2. Worker thread: Run() does the heavy part. It touches nothing of the session. It reports
 *    progress through GetProgress() (any thread) and vtkCommand::ProgressEvent (call data: a
 *    double* in [0, 1]; emitted ON THE WORKER THREAD, so an observer must only post the value
 *    to the GUI thread). Abort() (any thread) makes Run() stop at its next check (the VTK
 *    algorithms' AbortExecute where they support it, between stages otherwise).
 * 3. GUI thread: vtkChainMailSession::Commit(task) swaps the result in (pointer swaps, no
 *    heavy work) and emits the session's events. A task that failed, was aborted, or whose
 *    basis is stale (the scan it segmented was replaced meanwhile) commits nothing and the
 *    session keeps everything it had; GetError() / the session's GetLastError() say why.
 *
 * Save tasks (session file, deformed object, deformed scan) write in Run() through a
 * temporary file in the destination's folder renamed into place, so their Commit() only
 * records the result (the session's path, the recent-files list).
 *
 * Run() may be called once; a task is not reusable. Tasks hold references to the session's
 * images, not to the session itself, so a task may outlive its session (its Commit then fails).
 *
 * @sa vtkChainMailSession
 */

#ifndef vtkChainMailSessionTask_h
#define vtkChainMailSessionTask_h

#include "ChainMailSessionModule.h" // For export macro
#include "vtkObject.h"

#include <atomic> // For std::atomic
#include <memory> // For std::unique_ptr
#include <string> // For std::string

class vtkImageData;

class CHAINMAILSESSION_EXPORT vtkChainMailSessionTask : public vtkObject
{
public:
  static vtkChainMailSessionTask* New();
  vtkTypeMacro(vtkChainMailSessionTask, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Kinds
  {
    NONE = 0,
    LOAD_SCAN,          // read a scan file or a DICOM series
    LOAD_LABELS,        // read a label map (checked against the scan's geometry)
    SEGMENT,            // segment the scan with the session's segmentation settings
    BUILD,              // scan + labels -> grid -> lattice -> deformed image
    OPEN_SESSION,       // read a session file, its scan and labels, build, restore state
    SAVE_SESSION,       // write the session file
    SAVE_OBJECT,        // write the deformed object (.vts with Displacement)
    SAVE_DEFORMED_SCAN, // resample the scan through the deformation and write it
    SAVE_TISSUES,       // write the tissue table (JSON, or ITK-SNAP labels for .txt)
    SAVE_LABELS         // write the label map (segmentation result)
  };

  enum States
  {
    PENDING = 0, // made, Run() not called
    RUNNING,     // in Run()
    SUCCEEDED,   // Run() finished; ready to commit
    FAILED,      // Run() failed: GetError()
    ABORTED,     // Run() stopped by Abort()
    COMMITTED    // swapped into the session
  };

  /** What the task does (Kinds) and a short description for a progress dialog. */
  int GetKind() const { return this->Kind; }
  static const char* GetKindName(int kind);
  const std::string& GetDescription() const { return this->Description; }

  /** States; safe from any thread. */
  int GetState() const { return this->State.load(); }

  /**
   * The heavy part; call it on a worker thread (or on the GUI thread for scripted runs).
   * Returns true on success. Emits vtkCommand::StartEvent, ProgressEvent (double*) and
   * EndEvent on the calling thread.
   */
  bool Run();

  /** Ask Run() to stop; safe from any thread. Commit() of an aborted task does nothing. */
  void Abort();
  bool GetAbortRequested() const { return this->AbortRequested.load(); }

  /** Progress of Run() in [0, 1]; safe from any thread. */
  double GetProgress() const { return this->Progress.load(); }

  /** Why Run() or Commit() failed; empty otherwise. Read it after Run() returned. */
  const std::string& GetError() const { return this->Error; }

  /** Wall time of Run(), milliseconds. */
  double GetRunMilliseconds() const { return this->RunMilliseconds; }

  /**
   * The image a LOAD_SCAN, LOAD_LABELS or SEGMENT task produced, once Run() succeeded: a
   * segmentation preview can show it before (or without) Commit(). nullptr otherwise.
   */
  vtkImageData* GetImage() const;

  /** Something the commit will drop or change that the user should hear of; may be empty. */
  const std::string& GetWarning() const;

  /** The file the task reads or writes (empty for SEGMENT and BUILD). */
  const std::string& GetPath() const { return this->Path; }

  class vtkInternals; // the task's inputs and results (implementation detail)
  vtkInternals* GetInternals() { return this->Internals.get(); }

  /**
   * For Run()'s stages: set the progress and emit ProgressEvent; false once Abort() was
   * called (the stage should stop).
   */
  bool ReportProgress(double progress);

protected:
  vtkChainMailSessionTask();
  ~vtkChainMailSessionTask() override;

  friend class vtkChainMailSession;
  bool Execute();

  int Kind = NONE;
  std::string Description;
  std::string Path;
  std::atomic<int> State{ PENDING };
  std::atomic<bool> AbortRequested{ false };
  std::atomic<double> Progress{ 0.0 };
  std::string Error;
  double RunMilliseconds = 0.0;
  std::unique_ptr<vtkInternals> Internals;

private:
  vtkChainMailSessionTask(const vtkChainMailSessionTask&) = delete;
  void operator=(const vtkChainMailSessionTask&) = delete;
};

#endif
