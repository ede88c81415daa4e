/**
 * @class   vtkChainMailSession
 * @brief   the model a ChainMail viewer holds: scan, labels, tissues, object, drag, undo
 *
 * Everything of the viewer that is not Qt widgets or OpenGL, in the manner of ITK-SNAP's
 * Logic layer: what is loaded (a scan file or DICOM folder and series, a label map), the
 * segmentation settings, the tissue table, the build settings, the built object (a
 * vtkChainMailImageToGrid grid deformed by a vtkChainMailFilter), the deformed scan
 * (vtkChainMailDeformedImage, updated incrementally), obstacles, pins, relaxation, the
 * drag in progress, the undo history and session files.
 *
 * Threading. Every method of this class is for the GUI thread. Nothing heavy runs in them
 * but the work of one user action: a move (its cost is the deformation's, plus the
 * deformed image's update unless UpdateDeformedImage is off), an undo (proportional to
 * the elements it restores), a tissue edit (one pass over the elements). Long operations
 * (load, segment, build, open, save) are vtkChainMailSessionTask objects: New...Task() here
 * (GUI thread, cheap), Run() on a worker thread (progress, Abort()), Commit() here (GUI
 * thread, cheap). The synchronous forms (LoadScan(), BuildObject(), ...) do the three steps
 * on the calling thread, for scripts and tests. While a task runs the session stays usable:
 * a task reads private copies of the session's images (sharing their voxels, which the
 * session never modifies in place: it replaces images).
 *
 * Failure never loses state: a failed or aborted task, a bad file or a refused edit leaves
 * everything as it was, returns false, stores the reason in GetLastError() and emits
 * vtkCommand::ErrorEvent (call data: const char* message).
 *
 * Events (all on the GUI thread):
 * - ScanChangedEvent: a new scan (labels and object were dropped).
 * - LabelsChangedEvent: a new label map (loaded or segmented).
 * - TissuesChangedEvent: the tissue table changed (an edit, a load, an import).
 * - ObjectChangedEvent: a new object was built or dropped: rebuild the views' pipelines.
 * - DeformedEvent: element positions changed (a move, relaxation, undo, reset, restore).
 * - ConstraintsChangedEvent: obstacles or pins changed.
 * - HistoryChangedEvent: undo / redo availability or labels changed.
 * - vtkCommand::ModifiedEvent with each of the above.
 *
 * Session files are JSON (see SaveSession()).
 */

#ifndef vtkChainMailSession_h
#define vtkChainMailSession_h

#include "ChainMailSessionModule.h"  // For export macro
#include "vtkChainMailTissueTable.h" // For Tissue
#include "vtkChainMailUndoHistory.h" // For Record
#include "vtkCommand.h"              // For vtkCommand::UserEvent
#include "vtkObject.h"
#include "vtkSmartPointer.h" // For vtkSmartPointer

#include <memory> // For std::unique_ptr
#include <string> // For std::string
#include <vector> // For std::vector

class vtkChainMailDeformedImage;
class vtkChainMailFilter;
class vtkChainMailMoveList;
class vtkChainMailRecentFiles;
class vtkChainMailSessionTask;
class vtkImageData;
class vtkImplicitFunction;
class vtkLookupTable;
class vtkStructuredGrid;
class vtkUnsignedCharArray;

class CHAINMAILSESSION_EXPORT vtkChainMailSession : public vtkObject
{
public:
  static vtkChainMailSession* New();
  vtkTypeMacro(vtkChainMailSession, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Events
  {
    ScanChangedEvent = vtkCommand::UserEvent + 900,
    LabelsChangedEvent,
    TissuesChangedEvent,
    ObjectChangedEvent,
    DeformedEvent,
    ConstraintsChangedEvent,
    HistoryChangedEvent
  };

  /** Why the last call or commit failed; empty after a success. */
  const std::string& GetLastError() const { return this->LastError; }

  //----------------------------------------------------------------------------
  // Loading.

  ///@{
  /**
   * Tasks that read a scan (a file, or a DICOM folder; `series` picks a series by
   * identifier or prefix, empty for a file or a folder holding one series) or a label map
   * (which must have the scan's geometry). Committing a scan drops the labels, the object,
   * the deformation and the history; committing labels drops the object.
   */
  vtkChainMailSessionTask* NewLoadScanTask(const std::string& path, const std::string& series = "");
  vtkChainMailSessionTask* NewLoadLabelsTask(const std::string& path);
  bool LoadScan(const std::string& path, const std::string& series = "");
  bool LoadLabels(const std::string& path);
  ///@}

  /**
   * The DICOM series of a folder (reads headers only: may take a second on a large folder,
   * so call it off the GUI thread; it touches no session state and is thread-safe).
   * One "IDENTIFIER<TAB>MODALITY<TAB>DESCRIPTION<TAB>FILES" entry per series.
   */
  static bool ListSeries(
    const std::string& folder, std::vector<std::string>& series, std::string& why);

  /** Whether a path looks like a scan or label map this session can read (by extension, or a
   * folder). */
  static bool IsReadableImagePath(const std::string& path);

  /** The scan and label map (nullptr when none). Never modified in place: replaced. */
  vtkImageData* GetScan() const;
  vtkImageData* GetLabels() const;
  const std::string& GetScanPath() const { return this->ScanPath; }
  const std::string& GetSeries() const { return this->Series; }
  /** Where the labels came from: "" (none), "file" (GetLabelsPath()) or "segmentation". */
  const std::string& GetLabelsSource() const { return this->LabelsSource; }
  const std::string& GetLabelsPath() const { return this->LabelsPath; }
  /** The scan's intensity range (min, max); 0, 0 without a scan. */
  void GetScanRange(double range[2]) const;
  /** Voxel count of each label present (label, count pairs, ascending labels). */
  std::vector<std::pair<int, vtkIdType>> GetLabelCounts() const;

  //----------------------------------------------------------------------------
  // Segmentation.

  struct Threshold
  {
    double Lower; // lower <= value < upper gets Label
    double Upper;
    int Label;
  };
  struct SegmentationSettings
  {
    int Method = 0; // vtkChainMailScanSegmentation::Methods
    std::vector<Threshold> Thresholds;
    int NumberOfOtsuThresholds = 2;
    int Seed[3] = { 0, 0, 0 }; // voxel index of the scan
    double SeedLower = 0.0;
    double SeedUpper = 0.0;
    int SeedLabel = 1;
    double ConfidenceMultiplier = 2.5;
    int ConfidenceIterations = 3;
    double SmoothingSigma = 0.0;
    bool FillHoles = false;
    bool KeepLargestComponent = false;
  };

  ///@{
  /** The settings the next segmentation uses (checked by the task, not here). */
  void SetSegmentationSettings(const SegmentationSettings& settings);
  const SegmentationSettings& GetSegmentationSettings() const { return this->Segmentation; }
  ///@}

  /**
   * Segment the scan with the settings (a live preview runs one per settings change and
   * aborts the previous one). Committing replaces the labels (source "segmentation") and
   * drops the object. Fails without a scan.
   */
  vtkChainMailSessionTask* NewSegmentTask();
  bool Segment();

  //----------------------------------------------------------------------------
  // Tissue table.

  /**
   * The live table. Edit it through the calls below so that the object follows, and fetch
   * it again on TissuesChangedEvent: a build or a load may replace the object.
   */
  vtkChainMailTissueTable* GetTissueTable() const;

  /**
   * Add or replace a tissue, applied to the live object without a rebuild: the next move
   * uses its limits, relaxation its elastic range and rate. When the current deformation
   * breaks the new limits the edit is refused (false, GetLastError() names the link)
   * unless `resetIfViolated`: then the object returns to rest first (an undoable "Reset").
   * With an object, every table change (SetTissue, RemoveTissue, LoadTissueTable,
   * ImportITKSnapLabels) is one undo step that restores the whole table; undoing it is
   * refused, like an edit, when the deformation at that point breaks the restored limits.
   */
  bool SetTissue(const vtkChainMailTissueTable::Tissue& tissue, bool resetIfViolated = false);
  bool RemoveTissue(int label);

  ///@{
  /**
   * Replace the table from a file: the project's JSON, or the ITK-SNAP label description
   * format (`IDX R G B A VIS MSH "LABEL"`, by a .txt extension or content) which sets names
   * and colours of existing tissues and adds missing labels with default material. A bad
   * file changes nothing. Applied to the live object like SetTissue().
   */
  bool LoadTissueTable(const std::string& path, bool resetIfViolated = false);
  bool ImportITKSnapLabels(const std::string& path);
  ///@}

  ///@{
  /**
   * Write the table as JSON / as ITK-SNAP labels, atomically. Refuses a file the session
   * read (scan, labels, table) unless `overwrite`.
   */
  bool SaveTissueTable(const std::string& path, bool overwrite = false);
  bool ExportITKSnapLabels(const std::string& path, bool overwrite = false);
  ///@}

  const std::string& GetTissueTablePath() const { return this->TissueTablePath; }

  /** Colours by label (indexed lookup, label 0 transparent): for slice overlays and the 3D view. */
  vtkLookupTable* GetTissueLookupTable() const;

  //----------------------------------------------------------------------------
  // Building the object.

  struct BuildSettings
  {
    int Stride[3] = { 1, 1, 1 };
    vtkIdType TargetElementCount = 0; // > 0: smallest uniform stride keeping at most this many
    bool UseCrop = false;
    int Crop[6] = { 0, -1, 0, -1, 0, -1 }; // voxel indices, inclusive
    bool CropToLabels = true;
    double MaximumBytes = 0.0; // grid size cap; 0: physical memory
  };
  void SetBuildSettings(const BuildSettings& settings);
  const BuildSettings& GetBuildSettings() const { return this->Build_; }

  /**
   * Build the object from the scan and labels (labels required; label 0 is not part of the
   * object; every label needs a tissue). Run(): grid, lattice, full deformed image.
   * Committing swaps the new object in, clears pins and history, keeps the obstacles that
   * do not touch the new object (the others are dropped, named in a warning).
   */
  vtkChainMailSessionTask* NewBuildTask();
  bool BuildObject();

  ///@{
  /**
   * Freeing a dropped object (a rebuild, a new scan or session) takes tens of milliseconds at
   * millions of elements (its lattice, grids, deformed image and undo shadow). With
   * KeepDroppedObjects on, the session hands its references to them to the caller instead:
   * TakeDroppedObjects() after the call or commit that dropped the object, to release them
   * on another thread (nothing else uses them then; others' references, such as a view's
   * pipeline, go as usual). Off by default.
   */
  void SetKeepDroppedObjects(bool keep);
  bool GetKeepDroppedObjects() const;
  std::vector<vtkSmartPointer<vtkObjectBase>> TakeDroppedObjects();
  ///@}

  /** Whether an object is built. */
  bool HasObject() const;
  vtkIdType GetNumberOfElements() const;
  /** Grid dimensions of the object (0, 0, 0 when none). */
  void GetDimensions(int dims[3]) const;

  /**
   * The object: the rest grid (Label, Intensity, Color, Mask point data), the filter whose
   * output is the deformed grid (points + Displacement), the deformed scan. Each is nullptr
   * without an object and replaced (not modified) by a new build: re-fetch them on
   * ObjectChangedEvent. Do not move elements through the filter directly: use the drag
   * calls, so that undo and statistics stay right.
   */
  vtkStructuredGrid* GetRestGrid() const;
  vtkChainMailFilter* GetFilter() const;
  vtkStructuredGrid* GetDeformedGrid() const; // the filter's output, up to date
  vtkChainMailDeformedImage* GetDeformedImage() const;
  /**
   * The label map deformed like the scan, in the same pass (GetDeformedImage()'s second
   * output: each voxel shows the label of the tissue moved onto it, 0 where the object
   * left), on the same planes. nullptr without an object, and without labels of the scan's
   * size.
   */
  vtkImageData* GetDeformedLabels() const;

  ///@{
  /**
   * Whether DragTo() and the other state changes also update the deformed image (the slice
   * views' input) and time it (default on). Over the whole volume its update is the costly
   * part of a move when many elements moved (see the session benchmark): set the shown
   * planes with SetSliceIndices() so that it computes only those, or turn it off during a
   * drag and call GetDeformedImage()->Update() in idle time or on release instead.
   */
  vtkSetMacro(UpdateDeformedImage, bool);
  vtkGetMacro(UpdateDeformedImage, bool);
  vtkBooleanMacro(UpdateDeformedImage, bool);
  ///@}

  ///@{
  /**
   * Keep each update of the deformed image short, for a GUI thread: at most this many cells
   * are booked per update (vtkChainMailDeformedImage::SetMaximumCellsPerUpdate; 0, the
   * default, no limit; applied to the current deformed image and each new one). A state
   * change that moved more (the undo or release of a drag of a million elements) leaves the
   * rest queued and the slices showing the last complete state: IsDeformedImagePending()
   * says so, and ContinueDeformedImage() does the next part (call it in idle time until it
   * returns false). With a limit, Undo(), Redo() and ResetToRest() only change the state and
   * leave the whole update to ContinueDeformedImage(). The build and open tasks compute their
   * first image whole, on the worker.
   */
  void SetDeformedImageCellsPerUpdate(vtkIdType cells);
  vtkIdType GetDeformedImageCellsPerUpdate() const { return this->DeformedImageCellsPerUpdate; }
  bool IsDeformedImagePending() const;
  /** Does the next part of the queued work; returns whether work is left after it. */
  bool ContinueDeformedImage();
  ///@}

  ///@{
  /**
   * The planes the three slice views show, as voxel indices (i: sagittal, j: coronal, k:
   * axial) of the scan, zero-based; a negative index shows no plane along that axis. Once
   * set, the deformed image's updates (a move, undo, GetDeformedImage()->Update()) compute
   * only these planes (cost in proportion to the deformed cells crossing them): its output
   * is then up to date on these planes only, the other voxels lag until
   * ClearSliceIndices() (for a volume view or a whole-image consumer). Setting them updates
   * the deformed image now (unless UpdateDeformedImage is off) so that a newly shown plane
   * is current; kept across rebuilds. GetSliceIndices() returns false when not set.
   */
  void SetSliceIndices(int i, int j, int k);
  void ClearSliceIndices();
  bool GetSliceIndices(int ijk[3]) const;
  ///@}

  //----------------------------------------------------------------------------
  // The drag (picking stays in the GUI: vtkChainMailGrabWidget says which element).

  /** Grab element (i, j, k); false for an index outside the object or without one. */
  bool BeginDrag(int i, int j, int k);
  /**
   * Move the grabbed element toward world (x, y, z). Returns the fraction of the step
   * reached (1 unless pinned elements or obstacles block it), -1 on error. Updates the
   * statistics and (UpdateDeformedImage) the deformed image; emits DeformedEvent.
   */
  double DragTo(double x, double y, double z);
  /** Release: one undo step "Drag" for the whole drag (including relaxation meanwhile). */
  void EndDrag();
  bool IsDragging() const { return this->Dragging; }
  void GetDragElement(int ijk[3]) const;

  /**
   * A scripted drag through the same code: BeginDrag, DragTo, EndDrag per move (one undo
   * step each); after each move `relaxSweeps` sweeps holding the grabbed element (the CLI's
   * --relax). A cut line is a Cut, as the scalpel's (one undo step "Cut"), in file order.
   * Returns the lines applied; stops at the first failing one (GetLastError() names the
   * line).
   */
  int PlayMoves(vtkChainMailMoveList* moves, int relaxSweeps = 0);
  bool PlayMovesFile(const std::string& path, int relaxSweeps = 0);

  //----------------------------------------------------------------------------
  // Cutting (one undo step per cut).

  /**
   * The scalpel: sweep a blade from segment (a0, b0) to segment (a1, b1) through the deformed
   * object and sever every link it crosses (vtkChainMailFilter::Cut). Returns the links
   * severed (0: the sweep met none), -1 on error (no object, a degenerate blade). One undo
   * step "Cut"; undo heals exactly those links. Session files keep the severed links.
   */
  vtkIdType Cut(const double a0[3], const double b0[3], const double a1[3], const double b1[3]);
  /** Links severed in the object (cuts, and tearing of tissues with tear_stretch). */
  vtkIdType GetNumberOfSeveredLinks() const;

  //----------------------------------------------------------------------------
  // Pins (one undo step per call).

  bool SetPinned(int i, int j, int k, bool pinned);
  bool TogglePin(int i, int j, int k);
  bool IsPinned(int i, int j, int k) const;
  void ClearPins();
  /**
   * Elements the pin tool pinned. The filter pins them with the anchored tissues of the table
   * (Tissue::Anchored, set with SetTissue): GetFilter()->GetNumberOfPinned() counts both.
   */
  vtkIdType GetNumberOfPinned() const;
  /** One unsigned char per element, 1 = pinned (nullptr without an object): a view's input. */
  vtkUnsignedCharArray* GetPinnedMask() const;

  //----------------------------------------------------------------------------
  // Obstacles: spheres (the object stays outside) and planes (it stays on the normal's side).
  // Each add, move and removal is one undo step. Placing an obstacle so that it already
  // contains part of the object is refused (false, GetLastError() names the element).

  enum ObstacleTypes
  {
    SPHERE = 0,
    PLANE
  };
  struct Obstacle
  {
    int Type = SPHERE;
    double Center[3] = { 0, 0, 0 }; // sphere centre, or a point on the plane
    double Radius = 1.0;            // sphere only
    double Normal[3] = { 0, 0, 1 }; // plane only, unit length
  };

  /**
   * Returns the new obstacle's index, or -1. Consecutive SetObstacle() calls on the same
   * obstacle with nothing else in between (a widget drag) are one undo step.
   */
  int AddObstacle(const Obstacle& obstacle);
  bool SetObstacle(int index, const Obstacle& obstacle);
  bool RemoveObstacle(int index);
  void RemoveAllObstacles();
  int GetNumberOfObstacles() const { return static_cast<int>(this->Obstacles.size()); }
  const Obstacle& GetObstacle(int index) const { return this->Obstacles[index]; }
  /** The implicit function the filter uses for obstacle `index` (for the GUI's widgets). */
  vtkImplicitFunction* GetObstacleFunction(int index) const;

  //----------------------------------------------------------------------------
  // Relaxation in idle time.

  ///@{
  /** Play / pause: whether the GUI's idle handler should call RelaxStep(). */
  void SetRelaxationPlaying(bool playing);
  bool GetRelaxationPlaying() const { return this->RelaxationPlaying; }
  ///@}

  ///@{
  /**
   * Sweeps per RelaxStep() at most (the rate, >= 1; default 4), and the rest tolerance: a
   * sweep that moves no element more than this fraction of the shortest rest length ends
   * relaxation (default 1e-6, the chainmail tool's).
   */
  vtkSetClampMacro(RelaxationSweepsPerStep, int, 1, 10000);
  vtkGetMacro(RelaxationSweepsPerStep, int);
  vtkSetClampMacro(RelaxationTolerance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(RelaxationTolerance, double);
  ///@}

  /**
   * Relax for at most `budgetMilliseconds` (at least one sweep) and RelaxationSweepsPerStep
   * sweeps, holding the grabbed element during a drag. Returns the sweeps done (0 at rest:
   * the idle handler may sleep until the next DeformedEvent). The relaxation since the last
   * user action becomes one undo step "Relax" when playing stops or the next action starts
   * (during a drag it joins the drag's step).
   */
  int RelaxStep(double budgetMilliseconds);
  /** Whether the object is at rest (relaxation has nothing to do). */
  bool IsAtRest() const;
  /** A relaxation run the user started: up to `maxSweeps` sweeps, one undo step. */
  int Relax(int maxSweeps);

  //----------------------------------------------------------------------------
  // Undo / redo (Ctrl+Z / Ctrl+Shift+Z). Each restores element positions bit for bit.

  bool Undo();
  bool Redo();
  bool CanUndo() const;
  bool CanRedo() const;
  std::string GetUndoLabel() const;
  std::string GetRedoLabel() const;
  /** Return the object to rest: an undoable action "Reset". */
  bool ResetToRest();
  vtkChainMailUndoHistory* GetHistory() const;

  //----------------------------------------------------------------------------
  // Statistics of the last move.

  struct MoveStatistics
  {
    double DeformationMs = 0.0; // the ChainMail move
    double SliceMs = 0.0;       // the deformed image's update
    double SliceCpuMs = 0.0;    // the same, in this thread's CPU time (the machine may be busy)
    double GeometryMs = 0.0;    // recorded by the GUI (RecordGeometryTime)
    double RenderMs = 0.0;      // recorded by the GUI (RecordRenderTime)
    double RelaxMs = 0.0;       // the last RelaxStep()
    vtkIdType MovedCount = 0;   // elements the move changed
    vtkIdType SliceVoxels = 0;  // voxels the deformed image recomputed
    double Fraction = 0.0;      // of the step reached
  };
  const MoveStatistics& GetLastMoveStatistics() const { return this->Statistics; }
  void RecordGeometryTime(double ms) { this->Statistics.GeometryMs = ms; }
  void RecordRenderTime(double ms) { this->Statistics.RenderMs = ms; }

  //----------------------------------------------------------------------------
  // Saving.

  /**
   * Session file (JSON, written atomically): scan path, series and voxel checksum, labels
   * (path, or the segmentation settings that reproduce them, with checksum), tissue table,
   * build settings, obstacles, pins, relaxation settings, the deformation state and the
   * undo history. Element positions are stored bit for bit: the XOR of each coordinate's
   * bits with its rest value, zlib-compressed, base64 (mostly zeros, so small). Refuses a
   * file the session read unless `overwrite`.
   */
  vtkChainMailSessionTask* NewSaveSessionTask(const std::string& path, bool overwrite = false);
  bool SaveSession(const std::string& path, bool overwrite = false);

  /**
   * Reopen a session file: reads the scan (refused when missing or when its voxels changed
   * since the session was saved), the labels (or segments again), builds, restores pins,
   * obstacles, the exact element positions and the history. On failure nothing changes.
   */
  vtkChainMailSessionTask* NewOpenSessionTask(const std::string& path);
  bool OpenSession(const std::string& path);
  const std::string& GetSessionPath() const { return this->SessionPath; }

  ///@{
  /**
   * The deformed object (.vts, points + Displacement + the rest grid's arrays) and the
   * deformed scan (resampled image in any vtkChainMailScanWriter format by extension),
   * written atomically; refused over a file the session read unless `overwrite`.
   */
  vtkChainMailSessionTask* NewSaveObjectTask(const std::string& path, bool overwrite = false);
  bool SaveObject(const std::string& path, bool overwrite = false);
  vtkChainMailSessionTask* NewSaveDeformedScanTask(const std::string& path, bool overwrite = false);
  bool SaveDeformedScan(const std::string& path, bool overwrite = false);
  ///@}

  /** Write the label map (after a segmentation), atomically, format by extension. */
  vtkChainMailSessionTask* NewSaveLabelsTask(const std::string& path, bool overwrite = false);
  bool SaveLabels(const std::string& path, bool overwrite = false);

  /**
   * Whether writing `path` would replace a file the session read (scan, labels, tissue
   * table; a scan folder's files). Saving a session over the session file it opened is not
   * refused: that is Ctrl+S.
   */
  bool IsInputFile(const std::string& path) const;

  //----------------------------------------------------------------------------
  // Committing tasks.

  /**
   * Swap a finished task's result in (GUI thread; cheap). False, with nothing changed, for
   * a failed, aborted, stale or already committed task, or one of another session.
   */
  bool Commit(vtkChainMailSessionTask* task);

  //----------------------------------------------------------------------------
  // The recent-files list (loads and saves add to it; persistence is the GUI's).
  vtkChainMailRecentFiles* GetRecentFiles() const;

  //----------------------------------------------------------------------------
  // The default dataset.

  /**
   * The MR head of Debian's insighttoolkit5-examples (KmeansTest_T1UCharRaw.nii.gz, with
   * KmeansTest_T1KmeansPrelimSegmentation.nii.gz, labels 1-6) and the shipped tissue table
   * Data/tissues/mr_head_kmeans.json. False, with `why` naming each missing file and the
   * package to install, when something is missing.
   */
  static bool FindDefaultDataset(
    std::string& scan, std::string& labels, std::string& tissues, std::string& why);

  /**
   * Load the default dataset and build it (stride `stride`), synchronously: for scripts and
   * tests. A GUI does the same steps as tasks: FindDefaultDataset(), NewLoadScanTask(),
   * NewLoadLabelsTask(), LoadTissueTable() (cheap), NewBuildTask() with CropToLabels.
   */
  bool LoadDefaultDataset(int stride = 1);

  class vtkInternals; // the object and its state (implementation detail)

protected:
  vtkChainMailSession();
  ~vtkChainMailSession() override;

  bool Fail(const std::string& message);
  void Emit(unsigned long event);
  bool RunAndCommit(vtkChainMailSessionTask* task);
  vtkChainMailSessionTask* NewTask(int kind, const std::string& path);
  static vtkChainMailSessionTask* FailedTask(vtkChainMailSessionTask* task, const std::string& why);
  bool CheckWritable(const std::string& path, bool overwrite);
  void UpdateLookupTable();
  // Apply a table to the live object; with an object and a non-empty `label`, one undo step.
  bool ApplyTable(
    vtkChainMailTissueTable* candidate, bool resetIfViolated, const std::string& label);
  void DropObject(bool emit = true);
  // After element positions changed: the filter's output, the deformed image, DeformedEvent.
  // `deferSlices` (undo, redo, reset): with DeformedImageCellsPerUpdate, the deformed image
  // waits for ContinueDeformedImage().
  void AfterStateChange(bool timeSlices, bool deferSlices = false);
  // The slice indices onto the (new) deformed image.
  void ApplySliceIndices();
  // Give the deformed image the current labels when they changed since it got its last.
  void SyncDeformedLabels();
  // Close the current action as one undo step: the elements that differ from the shadow
  // state, the pins it flipped, the obstacles before it (when it changed them).
  void Record(const std::string& label, std::vector<vtkIdType> pinsFlipped,
    const std::string* obstaclesBefore, const std::string* tissuesBefore = nullptr);
  void RecordObstacles(const std::string& label, const std::string& before, int index);
  // End a drag and record pending relaxation before another action starts.
  void FinishPending();
  // The severed links that changed since the last record, into `r` (the shadow follows).
  void DiffSevered(vtkChainMailUndoHistory::Record& r);
  bool ApplySevered(const vtkChainMailUndoHistory::Record& r, bool undo);
  bool ElementIndex(int i, int j, int k, vtkIdType& id);
  bool ApplyPins();
  bool ApplyObstacles(std::vector<Obstacle> obstacles);
  double AbsoluteTolerance() const;
  int RelaxSweeps(int maxSweeps);
  bool ApplyRecord(const vtkChainMailUndoHistory::Record& record, bool undo);
  vtkSmartPointer<vtkStructuredGrid> CopyDeformedGrid();

  std::string LastError;
  // > 0 inside a call that reports its steps' failures itself, with context: the steps only
  // set LastError, so that a script sees each error once.
  int QuietFailures = 0;
  std::string ScanPath;
  std::string Series;
  std::string LabelsSource;
  std::string LabelsPath;
  std::string TissueTablePath;
  std::string SessionPath;
  SegmentationSettings Segmentation;
  BuildSettings Build_;
  std::vector<Obstacle> Obstacles;
  bool UpdateDeformedImage = true;
  vtkIdType DeformedImageCellsPerUpdate = 0;
  bool SliceIndicesSet = false;
  int SliceIndices[3] = { -1, -1, -1 };
  bool Dragging = false;
  int DragElement[3] = { -1, -1, -1 };
  bool RelaxationPlaying = false;
  int RelaxationSweepsPerStep = 4;
  double RelaxationTolerance = 1e-6;
  MoveStatistics Statistics;
  std::unique_ptr<vtkInternals> Internals;

private:
  vtkChainMailSession(const vtkChainMailSession&) = delete;
  void operator=(const vtkChainMailSession&) = delete;
};

#endif
