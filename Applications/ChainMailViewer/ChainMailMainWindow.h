// The viewer's main window: four views (axial, coronal, sagittal, 3D) around the linked
// cursor, the panels (data, segmentation, tissues, build, deform), menus, keyboard and status
// bar. It holds a vtkChainMailSession and only translates between it and Qt: long operations
// are the session's tasks, run here on a worker thread with a progress bar and Cancel, and
// committed back on the GUI thread.
#ifndef ChainMailMainWindow_h
#define ChainMailMainWindow_h

#include "ChainMailViewerOptions.h"

#include <QMainWindow>
#include <QPointer>
#include <QTimer>

#include "vtkChainMailSession.h"     // For vtkSmartPointer<vtkChainMailSession>
#include "vtkChainMailSessionTask.h" // For vtkSmartPointer<vtkChainMailSessionTask>
#include "vtkNew.h"
#include "vtkSmartPointer.h"

#include <functional>
#include <vector>

class ChainMailBuildPanel;
class ChainMailDataPanel;
class ChainMailDeformPanel;
class ChainMailObjectView;
class ChainMailSegmentationPanel;
class ChainMailSliceView;
class ChainMailTissuePanel;
class ChainMailViewerReporter;
class QAction;
class QLabel;
class QMenu;
class QProgressBar;
class QPushButton;
class QTabWidget;
class QThread;
class QWidget;
class vtkCallbackCommand;
class vtkChainMailSession;
class vtkChainMailSessionTask;
class vtkObject;

class ChainMailMainWindow : public QMainWindow
{
  Q_OBJECT
public:
  // `reporter` (not owned) receives every error and question.
  explicit ChainMailMainWindow(ChainMailViewerReporter* reporter, QWidget* parent = nullptr);
  ~ChainMailMainWindow() override;

  vtkChainMailSession* Session() const { return this->SessionObject; }
  ChainMailViewerReporter* Reporter() const { return this->ReporterObject; }
  ChainMailObjectView* ObjectView() const { return this->View3D; }
  // 0 sagittal, 1 coronal, 2 axial (the voxel axis normal to the slices).
  ChainMailSliceView* SliceView(int axis) const { return this->Slices[axis]; }
  // Window/level of the slice views; window <= 0: each image's full range.
  void SetSliceWindowLevel(double window, double level);
  ChainMailSegmentationPanel* SegmentationPanel() const { return this->SegmentPanel; }
  ChainMailDataPanel* DataPanelWidget() const { return this->DataPanel; }
  ChainMailTissuePanel* TissuePanel() const { return this->TissuesPanel; }
  ChainMailBuildPanel* BuildPanel() const { return this->BuildSettingsPanel; }
  ChainMailDeformPanel* DeformPanel() const { return this->DeformationPanel; }
  QLabel* StatusLabel() const { return this->StatusText; }

  // The start-up the command line asks for (asynchronous: emits StartupFinished).
  void Start(const ChainMailViewerOptions& options);
  bool StartupDone() const { return this->StartupComplete; }

  //--------------------------------------------------------------------------
  // Operations (menus, panels, drops, the command line and tests use the same calls).
  // Asynchronous ones run a session task; `done` (optional) gets whether it committed.
  using Done = std::function<void(bool)>;
  void OpenScan(const QString& path, const Done& done = Done());
  void OpenLabels(const QString& path, const Done& done = Done());
  bool OpenTissues(const QString& path);
  void OpenSession(const QString& path, const Done& done = Done());
  void BuildObject(const Done& done = Done());
  // A segmentation still running is cancelled (its result dropped, its `done` told false) and
  // this one starts once it has stopped: the live preview follows the latest settings.
  void Segment(const Done& done = Done());
  bool IsSegmenting() const;
  void SaveSession(const QString& path, const Done& done = Done());
  void SaveObject(const QString& path, const Done& done = Done());
  void SaveDeformedScan(const QString& path, const Done& done = Done());
  void SaveLabels(const QString& path, const Done& done = Done());
  bool PlayMoves(const QString& path);
  // A PNG of the window, through a temporary file renamed into place. Refuses a file the
  // viewer reads (scan, labels, tissue table, session, moves; the same device and inode, so
  // through links too); on failure `why` says why (with the OS reason).
  bool SaveScreenshot(const QString& path, QString* why = nullptr);
  // Whether `path` is one of the files this window was started on or its session read.
  bool IsInputFile(const QString& path) const;
  // Asks the reporter whether to replace a file the session read; false: do not write.
  bool ConfirmOverwrite(const QString& path, bool& overwrite);

  // Runs `task` on a worker thread (one at a time); commits it on the GUI thread.
  void RunTask(vtkChainMailSessionTask* task, const Done& done = Done());
  bool IsBusy() const { return this->Running != nullptr || this->Preparer != nullptr; }
  void CancelTask();
  // Milliseconds of the longest GUI-thread stretch spent in this window's own handlers
  // (commits, renders) since the last reset: the event loop's budget is 100 ms.
  double LongestHandlerMs() const { return this->LongestHandlerTime; }
  // The same without the draws of the views (OpenGL; software rendering under Xvfb).
  double LongestWorkMs() const { return this->LongestWorkTime; }
  void ResetLongestHandler() { this->LongestHandlerTime = this->LongestWorkTime = 0.0; }
  // Edit > Undo / Redo (Ctrl+Z, Ctrl+Shift+Z): a dialog when the step cannot be applied.
  void Undo();
  void Redo();

  // Views.
  void SetActiveView(int view); // 0, 1, 2: the slice view of that axis; 3: the 3D view
  int ActiveView() const { return this->Active; }
  void SetCursor(int i, int j, int k);
  void StepSlice(int delta);
  void ResetCamera();
  void SetOverlayOpacity(double opacity);
  void RenderAll();
  // Draw the views in the next event-loop turns (`objectView` false: the slice views only).
  void ScheduleRender(bool objectView = true);

  // Cells of the deformed scan's bookkeeping per event-loop turn (about 30 ms on a slow core).
  static constexpr vtkIdType SliceCellsPerTurn = 100000;

  // Frames the 3D view rendered in the last second.
  double FramesPerSecond() const { return this->Fps; }

signals:
  void StartupFinished(bool ok);
  void TaskFinished(bool ok);
  void SeedPicked(int i, int j, int k);

protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;
  bool eventFilter(QObject* watched, QEvent* event) override;

private:
  void BuildMenus();
  void BuildViews();
  void BuildPanels();
  void BuildStatusBar();
  void LoadRecentFiles();
  void StoreRecentFiles();
  void FillRecentMenu();
  void ShowError(const QString& title, const QString& message);
  void ShowPlanesOnly();
  // While the deformed scan has queued work: its next part in the next event-loop turn.
  void ContinueSlices();
  void UpdateSliceImages();
  void UpdateLabelOverlay();
  void UpdateActions();
  void UpdateStatus();
  void OnSessionEvent(unsigned long event);
  static void SessionCallback(vtkObject*, unsigned long event, void* self, void*);
  void OnTaskFinished();
  void PrepareObjectView();
  // Free the objects the session dropped (a rebuild's old object) on a worker thread.
  void ReleaseDroppedObjects();
  void OnObjectViewPrepared();
  void PollTask();
  void RelaxTick();
  void OpenPath(const QString& path, bool askKind);
  void StartChain();
  void FinishStart(bool ok);
  void TimeHandler(double startSeconds, bool render = false);

  ChainMailViewerReporter* ReporterObject;
  vtkSmartPointer<vtkChainMailSession> SessionObject;
  vtkNew<vtkCallbackCommand> SessionObserver;
  ChainMailViewerOptions Options;
  bool StartupComplete = false;
  bool StartupOk = true;

  // Views.
  ChainMailObjectView* View3D = nullptr;
  ChainMailSliceView* Slices[3] = { nullptr, nullptr, nullptr };
  QWidget* ViewArea = nullptr;
  int Active = 2;
  int Cursor[3] = { 0, 0, 0 };
  int CursorDims[3] = { 0, 0, 0 };
  bool RenderPending = false;
  bool RenderObjectPending = false;
  bool ShowingDeformed = false;
  bool SlicesDeferred = false;
  bool SlicesContinuing = false;

  // Panels.
  QTabWidget* Tabs = nullptr;
  ChainMailDataPanel* DataPanel = nullptr;
  ChainMailSegmentationPanel* SegmentPanel = nullptr;
  ChainMailTissuePanel* TissuesPanel = nullptr;
  ChainMailBuildPanel* BuildSettingsPanel = nullptr;
  ChainMailDeformPanel* DeformationPanel = nullptr;

  // Actions.
  QAction* UndoAction = nullptr;
  QAction* RedoAction = nullptr;
  QAction* ResetAction = nullptr;
  QMenu* RecentMenu = nullptr;

  // The running task.
  vtkSmartPointer<vtkChainMailSessionTask> Running;
  Done RunningDone;
  bool Superseded = false;    // the running task's result is no longer wanted
  bool SegmentQueued = false; // a segmentation waits for the cancelled one to stop
  Done QueuedSegmentDone;
  QThread* Worker = nullptr;
  // The 3D view's surface of a new object, built off the GUI thread; the task's `done` waits.
  QThread* Preparer = nullptr;
  std::vector<QPointer<QThread>> Releasers; // freeing dropped objects (waited for on close)
  Done PreparedDone;
  bool PreparedOk = false;
  QTimer ProgressTimer;
  QProgressBar* Progress = nullptr;
  QPushButton* CancelButton = nullptr;
  QLabel* TaskLabel = nullptr;
  double LongestHandlerTime = 0.0;
  double LongestWorkTime = 0.0;

  // Status bar and timers.
  QLabel* StatusText = nullptr;
  QLabel* ElementsText = nullptr;
  QLabel* TimingText = nullptr;
  QLabel* FpsText = nullptr;
  QTimer RelaxTimer;
  QTimer FpsTimer;
  int FramesThisSecond = 0;
  double Fps = 0.0;
};

#endif
