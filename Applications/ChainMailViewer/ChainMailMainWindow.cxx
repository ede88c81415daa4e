#include "ChainMailMainWindow.h"

#include "ChainMailObjectView.h"
#include "ChainMailPanels.h"
#include "ChainMailSliceView.h"
#include "ChainMailViewerReporter.h"

#include "vtkCallbackCommand.h"
#include "vtkChainMailDeformedImage.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailGrabWidget.h"
#include "vtkChainMailOutputFile.h"
#include "vtkChainMailRecentFiles.h"
#include "vtkChainMailRenderHelper.h"
#include "vtkChainMailSession.h"
#include "vtkChainMailSessionTask.h"
#include "vtkImageData.h"
#include "vtkLookupTable.h"
#include "vtkTimerLog.h"

#include <QAction>
#include <QApplication>
#include <QBuffer>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QImage>
#include <QLabel>
#include <QMenuBar>
#include <QMimeData>
#include <QPainter>
#include <QProgressBar>
#include <QPushButton>
#include <QSaveFile>
#include <QSettings>
#include <QSlider>
#include <QStatusBar>
#include <QTabWidget>
#include <QThread>
#include <QUrl>
#include <QVBoxLayout>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <cmath>
#include <iostream>
#include <sys/stat.h>
#include <unistd.h>

namespace
{
// The status message: asks for no width (a long message must not push the numbers beside
// it) and draws what fits, elided, the whole text in its tooltip.
class ElidedLabel : public QLabel
{
public:
  explicit ElidedLabel(QWidget* parent)
    : QLabel(parent)
  {
    this->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  }
  QSize minimumSizeHint() const override { return QSize(0, QLabel::minimumSizeHint().height()); }
  QSize sizeHint() const override { return QSize(80, QLabel::sizeHint().height()); }

protected:
  void paintEvent(QPaintEvent*) override
  {
    QPainter painter(this);
    const QRect r = this->contentsRect();
    const QString shown = this->fontMetrics().elidedText(this->text(), Qt::ElideRight, r.width());
    painter.drawText(r, Qt::AlignVCenter | Qt::AlignLeft, shown);
    this->setToolTip(shown == this->text() ? QString() : this->text());
  }
};

QString Q(const std::string& s)
{
  return QString::fromStdString(s);
}

std::string S(const QString& s)
{
  return s.toStdString();
}

// A view with its title above it, for the 2x2 layout.
QWidget* Titled(const QString& title, QWidget* view, QWidget* parent)
{
  auto* box = new QWidget(parent);
  auto* layout = new QVBoxLayout(box);
  layout->setContentsMargins(1, 1, 1, 1);
  layout->setSpacing(1);
  auto* label = new QLabel(title, box);
  label->setStyleSheet("QLabel { color: #ddd; background: #333; padding: 1px 4px; }");
  layout->addWidget(label);
  layout->addWidget(view, 1);
  return box;
}
}

ChainMailMainWindow::ChainMailMainWindow(ChainMailViewerReporter* reporter, QWidget* parent)
  : QMainWindow(parent)
  , ReporterObject(reporter)
  , SessionObject(vtkSmartPointer<vtkChainMailSession>::New())
{
  this->setWindowTitle("ChainMailViewer");
  this->setAcceptDrops(true);
  this->SessionObserver->SetCallback(&ChainMailMainWindow::SessionCallback);
  this->SessionObserver->SetClientData(this);
  for (unsigned long event : { static_cast<unsigned long>(vtkChainMailSession::ScanChangedEvent),
         static_cast<unsigned long>(vtkChainMailSession::LabelsChangedEvent),
         static_cast<unsigned long>(vtkChainMailSession::TissuesChangedEvent),
         static_cast<unsigned long>(vtkChainMailSession::ObjectChangedEvent),
         static_cast<unsigned long>(vtkChainMailSession::DeformedEvent),
         static_cast<unsigned long>(vtkChainMailSession::ConstraintsChangedEvent),
         static_cast<unsigned long>(vtkChainMailSession::HistoryChangedEvent) })
  {
    this->SessionObject->AddObserver(event, this->SessionObserver);
  }
  // The deformed scan's bookkeeping after a move of millions of elements (an undo, a drag's
  // release) takes a third of a microsecond per cell: in steps of this many cells, one per
  // event-loop turn (ContinueSlices), so that no turn of the GUI thread is long.
  this->SessionObject->SetDeformedImageCellsPerUpdate(SliceCellsPerTurn);
  // A dropped object of millions of elements takes tens of ms to free: a worker frees it.
  this->SessionObject->SetKeepDroppedObjects(true);

  this->BuildViews();
  this->BuildPanels();
  this->BuildMenus();
  this->BuildStatusBar();
  this->LoadRecentFiles();

  this->ProgressTimer.setInterval(50);
  connect(&this->ProgressTimer, &QTimer::timeout, this, &ChainMailMainWindow::PollTask);
  this->RelaxTimer.setInterval(15);
  connect(&this->RelaxTimer, &QTimer::timeout, this, &ChainMailMainWindow::RelaxTick);
  this->RelaxTimer.start();
  this->FpsTimer.setInterval(1000);
  connect(&this->FpsTimer, &QTimer::timeout, this,
    [this]()
    {
      this->Fps = this->FramesThisSecond;
      this->FramesThisSecond = 0;
      this->UpdateStatus();
    });
  this->FpsTimer.start();
  this->UpdateActions();
  this->SetActiveView(2);
}

ChainMailMainWindow::~ChainMailMainWindow()
{
  this->CancelTask();
  if (this->Worker)
  {
    this->Worker->wait();
  }
  if (this->Preparer)
  {
    this->Preparer->wait();
  }
  for (const QPointer<QThread>& releaser : this->Releasers)
  {
    if (releaser)
    {
      releaser->wait();
    }
  }
  this->SessionObject->RemoveObserver(this->SessionObserver);
}

//------------------------------------------------------------------------------
void ChainMailMainWindow::BuildViews()
{
  this->ViewArea = new QWidget(this);
  auto* grid = new QGridLayout(this->ViewArea);
  grid->setContentsMargins(0, 0, 0, 0);
  grid->setSpacing(2);
  for (int axis = 0; axis < 3; ++axis)
  {
    auto* view = new ChainMailSliceView(axis, this->ViewArea);
    this->Slices[axis] = view;
    connect(view, &ChainMailSliceView::VoxelClicked, this,
      [this](int i, int j, int k)
      {
        this->SetCursor(i, j, k);
        emit this->SeedPicked(i, j, k);
      });
    connect(
      view, &ChainMailSliceView::SliceStepped, this, [this](int delta) { this->StepSlice(delta); });
    connect(view, &ChainMailSliceView::Activated, this, [this](int a) { this->SetActiveView(a); });
  }
  this->View3D = new ChainMailObjectView(this->ViewArea);
  this->View3D->SetSession(this->SessionObject);
  this->View3D->installEventFilter(this);
  connect(this->View3D, &ChainMailObjectView::DragMoved, this,
    [this]()
    {
      ++this->FramesThisSecond;
      // A slow deformed-scan update (a large region moved) would hold every mouse move: the
      // slices then follow once, when the drag ends.
      if (this->SessionObject->GetUpdateDeformedImage() &&
        this->SessionObject->GetLastMoveStatistics().SliceMs > 30.0)
      {
        this->SessionObject->SetUpdateDeformedImage(false);
        this->SlicesDeferred = true;
      }
      this->UpdateStatus();
    });
  connect(this->View3D, &ChainMailObjectView::DragEnded, this,
    [this]()
    {
      if (this->SlicesDeferred)
      {
        const double start = vtkTimerLog::GetUniversalTime();
        this->SlicesDeferred = false;
        this->SessionObject->SetUpdateDeformedImage(true);
        if (vtkChainMailDeformedImage* deformed = this->SessionObject->GetDeformedImage())
        {
          deformed->Update(); // the first part; ContinueSlices does the rest
        }
        this->UpdateSliceImages();
        this->ContinueSlices();
        this->TimeHandler(start);
        this->ScheduleRender();
      }
    });
  connect(
    this->View3D, &ChainMailObjectView::PinToggled, this, [this]() { this->ScheduleRender(); });
  connect(this->View3D, &ChainMailObjectView::CutMade, this,
    [this](long long severed)
    {
      if (severed < 0)
      {
        this->ShowError("Cut", Q(this->SessionObject->GetLastError()));
        return;
      }
      // Short enough for the status bar's room beside the timings (it elided a longer one).
      const long long total = this->SessionObject->GetNumberOfSeveredLinks();
      this->StatusText->setText(total == severed
          ? QString("cut %1 links").arg(severed)
          : QString("cut %1 links, %2 in all").arg(severed).arg(total));
      this->ScheduleRender();
    });
  // ITK-SNAP's layout: axial and sagittal on top, coronal and 3D below.
  grid->addWidget(Titled("Axial", this->Slices[2], this->ViewArea), 0, 0);
  grid->addWidget(Titled("Sagittal", this->Slices[0], this->ViewArea), 0, 1);
  grid->addWidget(Titled("Coronal", this->Slices[1], this->ViewArea), 1, 0);
  grid->addWidget(Titled("3D (drag the object; P pins)", this->View3D, this->ViewArea), 1, 1);
  this->setCentralWidget(this->ViewArea);
}

void ChainMailMainWindow::BuildPanels()
{
  auto* tabs = new QTabWidget(this);
  this->Tabs = tabs;
  this->DataPanel = new ChainMailDataPanel(this, tabs);
  this->SegmentPanel = new ChainMailSegmentationPanel(this, tabs);
  this->TissuesPanel = new ChainMailTissuePanel(this, tabs);
  this->BuildSettingsPanel = new ChainMailBuildPanel(this, tabs);
  this->DeformationPanel = new ChainMailDeformPanel(this, tabs);
  tabs->addTab(this->DataPanel, "Data");
  tabs->addTab(this->SegmentPanel, "Segment");
  tabs->addTab(this->TissuesPanel, "Tissues");
  tabs->addTab(this->BuildSettingsPanel, "Build");
  tabs->addTab(this->DeformationPanel, "Deform");
  tabs->setCurrentWidget(this->DeformationPanel);
  auto* dock = new QDockWidget("Tools", this);
  dock->setObjectName("Tools");
  dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  dock->setWidget(tabs);
  this->addDockWidget(Qt::LeftDockWidgetArea, dock);
  connect(this, &ChainMailMainWindow::SeedPicked, this,
    [this](int i, int j, int k)
    {
      if (this->SegmentPanel->PickingSeed())
      {
        this->SegmentPanel->SetSeed(i, j, k);
      }
    });
}

void ChainMailMainWindow::BuildMenus()
{
  QMenu* file = this->menuBar()->addMenu("&File");
  QAction* open = file->addAction("Open &scan...", this,
    [this]()
    {
      QString path = QFileDialog::getOpenFileName(this, "Open scan", QString(),
        "Scans (*.nrrd *.nhdr *.mha *.mhd *.nii *.nii.gz *.dcm);;All files (*)");
      if (!path.isEmpty())
      {
        this->OpenScan(path);
      }
    });
  open->setShortcut(QKeySequence::Open);
  file->addAction("Open &DICOM folder...", this,
    [this]()
    {
      QString path = QFileDialog::getExistingDirectory(this, "Open DICOM folder");
      if (!path.isEmpty())
      {
        this->OpenScan(path);
      }
    });
  file->addAction("Open &label map...", this,
    [this]()
    {
      QString path = QFileDialog::getOpenFileName(this, "Open label map", QString(),
        "Label maps (*.nrrd *.nhdr *.mha *.mhd *.nii *.nii.gz);;All files (*)");
      if (!path.isEmpty())
      {
        this->OpenLabels(path);
      }
    });
  file->addAction("Open &tissue table...", this,
    [this]()
    {
      QString path = QFileDialog::getOpenFileName(
        this, "Open tissue table", QString(), "Tissue tables (*.json *.txt);;All files (*)");
      if (!path.isEmpty())
      {
        this->OpenTissues(path);
      }
    });
  file->addAction("Open s&ession...", this,
    [this]()
    {
      QString path = QFileDialog::getOpenFileName(
        this, "Open session", QString(), "Sessions (*.json);;All files (*)");
      if (!path.isEmpty())
      {
        this->OpenSession(path);
      }
    });
  this->RecentMenu = file->addMenu("&Recent files");
  connect(this->RecentMenu, &QMenu::aboutToShow, this, &ChainMailMainWindow::FillRecentMenu);
  file->addSeparator();
  QAction* save = file->addAction("Save session &as...", this,
    [this]()
    {
      QString path = QFileDialog::getSaveFileName(
        this, "Save session", Q(this->SessionObject->GetSessionPath()), "Sessions (*.json)");
      if (!path.isEmpty())
      {
        this->SaveSession(path);
      }
    });
  save->setShortcut(QKeySequence::Save);
  file->addAction("Save deformed &object (.vts)...", this,
    [this]()
    {
      QString path = QFileDialog::getSaveFileName(
        this, "Save deformed object", QString(), "VTK structured grids (*.vts)");
      if (!path.isEmpty())
      {
        this->SaveObject(path);
      }
    });
  file->addAction("Save deformed s&can...", this,
    [this]()
    {
      QString path = QFileDialog::getSaveFileName(
        this, "Save deformed scan", QString(), "Scans (*.nii.gz *.nii *.nrrd *.mha *.mhd)");
      if (!path.isEmpty())
      {
        this->SaveDeformedScan(path);
      }
    });
  file->addAction("Save label &map...", this,
    [this]()
    {
      QString path = QFileDialog::getSaveFileName(
        this, "Save label map", QString(), "Label maps (*.nii.gz *.nii *.nrrd *.mha *.mhd)");
      if (!path.isEmpty())
      {
        this->SaveLabels(path);
      }
    });
  file->addAction("Save scree&nshot (PNG)...", this,
    [this]()
    {
      QString path =
        QFileDialog::getSaveFileName(this, "Save screenshot", QString(), "PNG images (*.png)");
      QString why;
      if (!path.isEmpty() && !this->SaveScreenshot(path, &why))
      {
        this->ShowError("Screenshot", why);
      }
    });
  file->addSeparator();
  QAction* quit = file->addAction("&Quit", this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = this->menuBar()->addMenu("&Edit");
  this->UndoAction = edit->addAction("&Undo", this, [this]() { this->Undo(); });
  this->UndoAction->setShortcut(QKeySequence("Ctrl+Z"));
  this->RedoAction = edit->addAction("&Redo", this, [this]() { this->Redo(); });
  this->RedoAction->setShortcuts({ QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y") });
  this->ResetAction = edit->addAction("Reset to &rest", this,
    [this]()
    {
      if (!this->SessionObject->ResetToRest() && !this->SessionObject->GetLastError().empty())
      {
        this->ShowError("Reset", Q(this->SessionObject->GetLastError()));
      }
    });

  // Keys of the view area only: panels keep their arrows and letters.
  QMenu* view = this->menuBar()->addMenu("&View");
  auto viewKey = [this, view](const QString& text, const QList<QKeySequence>& keys, auto slot)
  {
    QAction* action = view->addAction(text, this, slot);
    action->setShortcuts(keys);
    action->setShortcutContext(Qt::WidgetWithChildrenShortcut);
    this->ViewArea->addAction(action);
    return action;
  };
  viewKey("Reset &camera", { QKeySequence("R") }, [this]() { this->ResetCamera(); });
  viewKey("Next slice", { QKeySequence(Qt::Key_Up), QKeySequence(Qt::Key_PageUp) },
    [this]() { this->StepSlice(1); });
  viewKey("Previous slice", { QKeySequence(Qt::Key_Down), QKeySequence(Qt::Key_PageDown) },
    [this]() { this->StepSlice(-1); });
  viewKey("Axial view", { QKeySequence("1") }, [this]() { this->SetActiveView(2); });
  viewKey("Coronal view", { QKeySequence("2") }, [this]() { this->SetActiveView(1); });
  viewKey("Sagittal view", { QKeySequence("3") }, [this]() { this->SetActiveView(0); });
  viewKey("3D view", { QKeySequence("4") }, [this]() { this->SetActiveView(3); });
  viewKey("Pin / free the element under the cursor", { QKeySequence("P") },
    [this]() { this->View3D->TogglePinUnderCursor(); });
}

void ChainMailMainWindow::BuildStatusBar()
{
  this->StatusText = new ElidedLabel(this);
  this->StatusText->setObjectName("StatusMessage");
  this->ElementsText = new QLabel(this);
  this->TimingText = new QLabel(this);
  this->FpsText = new QLabel(this);
  this->TaskLabel = new QLabel(this);
  this->Progress = new QProgressBar(this);
  this->Progress->setRange(0, 1000);
  this->Progress->setMaximumWidth(160);
  this->CancelButton = new QPushButton("Cancel", this);
  connect(this->CancelButton, &QPushButton::clicked, this, &ChainMailMainWindow::CancelTask);
  // Fixed room for the numbers, so that a long message never squeezes them.
  this->ElementsText->setMinimumWidth(
    this->fontMetrics().horizontalAdvance("0000000 elements (000x000x000)"));
  this->TimingText->setMinimumWidth(this->fontMetrics().horizontalAdvance(
    "move: deform 0000.0 ms, geometry 000.0 ms, slices 0000.0 ms, render 000.0 ms"));
  this->FpsText->setMinimumWidth(this->fontMetrics().horizontalAdvance("000 fps"));
  this->statusBar()->addWidget(this->StatusText, 1);
  this->statusBar()->addPermanentWidget(this->ElementsText);
  this->statusBar()->addPermanentWidget(this->TimingText);
  this->statusBar()->addPermanentWidget(this->FpsText);
  this->statusBar()->addPermanentWidget(this->TaskLabel);
  this->statusBar()->addPermanentWidget(this->Progress);
  this->statusBar()->addPermanentWidget(this->CancelButton);
  this->TaskLabel->hide();
  this->Progress->hide();
  this->CancelButton->hide();
}

//------------------------------------------------------------------------------
void ChainMailMainWindow::LoadRecentFiles()
{
  QSettings settings("ChainMail", "ChainMailViewer");
  this->SessionObject->GetRecentFiles()->FromText(S(settings.value("recentFiles").toString()));
}

void ChainMailMainWindow::StoreRecentFiles()
{
  QSettings settings("ChainMail", "ChainMailViewer");
  settings.setValue("recentFiles", Q(this->SessionObject->GetRecentFiles()->ToText()));
}

void ChainMailMainWindow::FillRecentMenu()
{
  this->RecentMenu->clear();
  vtkChainMailRecentFiles* recent = this->SessionObject->GetRecentFiles();
  recent->RemoveMissing();
  for (int n = 0; n < recent->GetNumberOfFiles(); ++n)
  {
    const auto& entry = recent->GetEntry(n);
    QString path = Q(entry.Path);
    int kind = entry.Kind;
    this->RecentMenu->addAction(
      QString("%1 (%2)").arg(path, vtkChainMailRecentFiles::GetKindName(kind)), this,
      [this, path, kind]()
      {
        switch (kind)
        {
          case vtkChainMailRecentFiles::LABELS:
            this->OpenLabels(path);
            break;
          case vtkChainMailRecentFiles::TISSUES:
            this->OpenTissues(path);
            break;
          case vtkChainMailRecentFiles::SESSION:
            this->OpenSession(path);
            break;
          default:
            this->OpenScan(path);
        }
      });
  }
  if (recent->GetNumberOfFiles() == 0)
  {
    this->RecentMenu->addAction("(none)")->setEnabled(false);
  }
}

//------------------------------------------------------------------------------
void ChainMailMainWindow::ShowError(const QString& title, const QString& message)
{
  this->StatusText->setText(title + ": " + message);
  this->ReporterObject->Error(this, title, message);
}

void ChainMailMainWindow::SessionCallback(vtkObject*, unsigned long event, void* self, void*)
{
  static_cast<ChainMailMainWindow*>(self)->OnSessionEvent(event);
}

void ChainMailMainWindow::OnSessionEvent(unsigned long event)
{
  switch (event)
  {
    case vtkChainMailSession::ScanChangedEvent:
      this->ShowingDeformed = false;
      this->UpdateSliceImages();
      this->UpdateLabelOverlay();
      this->DataPanel->Refresh();
      this->SegmentPanel->Refresh();
      this->BuildSettingsPanel->Refresh();
      break;
    case vtkChainMailSession::LabelsChangedEvent:
      this->UpdateLabelOverlay();
      this->DataPanel->Refresh();
      this->BuildSettingsPanel->Refresh();
      break;
    case vtkChainMailSession::TissuesChangedEvent:
      this->View3D->TissuesChanged();
      this->UpdateLabelOverlay();
      this->TissuesPanel->Refresh();
      this->DataPanel->Refresh();
      if (this->SessionObject->HasObject() && this->View3D->GetGrabWidget()->GetEnabled())
      {
        this->View3D->GetHelper()->Update(); // the object shown: its tissue colours
      }
      break;
    case vtkChainMailSession::ObjectChangedEvent:
      this->View3D->ObjectChanged();
      this->PrepareObjectView();
      this->ShowingDeformed = false;
      this->UpdateSliceImages();
      this->BuildSettingsPanel->Refresh();
      this->DeformationPanel->Refresh();
      break;
    case vtkChainMailSession::DeformedEvent:
      this->UpdateSliceImages();
      this->ContinueSlices();
      break;
    case vtkChainMailSession::ConstraintsChangedEvent:
      this->View3D->ConstraintsChanged();
      this->DeformationPanel->Refresh();
      break;
    case vtkChainMailSession::HistoryChangedEvent:
      this->UpdateActions();
      break;
    default:
      break;
  }
  this->UpdateStatus();
  this->ScheduleRender();
}

void ChainMailMainWindow::UpdateSliceImages()
{
  vtkImageData* image = this->SessionObject->GetScan();
  vtkChainMailDeformedImage* deformed = this->SessionObject->GetDeformedImage();
  if (deformed && this->SessionObject->HasObject())
  {
    // The deformed anatomy; at rest it is the scan itself.
    vtkImageData* out = deformed->GetOutput();
    if (out && out->GetNumberOfPoints() > 0)
    {
      image = out;
      this->ShowingDeformed = true;
    }
  }
  int dims[3] = { 0, 0, 0 };
  if (image)
  {
    image->GetDimensions(dims);
  }
  if (!std::equal(dims, dims + 3, this->CursorDims))
  {
    // A new scan: the cursor starts in its middle.
    for (int a = 0; a < 3; ++a)
    {
      this->Cursor[a] = dims[a] / 2;
      this->CursorDims[a] = dims[a];
    }
  }
  for (auto* view : this->Slices)
  {
    view->SetImage(image);
    view->SetCursor(this->Cursor);
  }
  this->ShowPlanesOnly();
  this->UpdateLabelOverlay();
}

void ChainMailMainWindow::ContinueSlices()
{
  if (this->SlicesContinuing || !this->SessionObject->IsDeformedImagePending())
  {
    return;
  }
  this->SlicesContinuing = true;
  this->StatusText->setText("Updating the slices ...");
  QTimer::singleShot(0, this,
    [this]()
    {
      this->SlicesContinuing = false;
      const double start = vtkTimerLog::GetUniversalTime();
      const bool more = this->SessionObject->ContinueDeformedImage();
      this->TimeHandler(start);
      if (more)
      {
        this->ContinueSlices();
        return;
      }
      this->StatusText->setText(QString());
      this->UpdateSliceImages();
      this->ScheduleRender(false); // the 3D view drew the state already
    });
}

void ChainMailMainWindow::ShowPlanesOnly()
{
  // The deformed image computes only the three planes shown, on every move and during the
  // drag (1-3 s a move over the whole head otherwise); a new plane is computed when shown.
  vtkChainMailSession* s = this->SessionObject;
  int shown[3];
  const bool set = s->GetSliceIndices(shown);
  if (!set || !std::equal(shown, shown + 3, this->Cursor))
  {
    s->SetSliceIndices(this->Cursor[0], this->Cursor[1], this->Cursor[2]);
  }
}

void ChainMailMainWindow::UpdateLabelOverlay()
{
  vtkImageData* labels = this->SessionObject->GetLabels();
  // Over the deformed anatomy, the labels deformed with it (the tissue moved onto a voxel).
  vtkImageData* deformed = this->SessionObject->GetDeformedLabels();
  if (this->ShowingDeformed && deformed)
  {
    labels = deformed;
  }
  vtkLookupTable* colors = this->SessionObject->GetTissueLookupTable();
  for (auto* view : this->Slices)
  {
    view->SetLabels(labels, colors);
    view->SetOverlayOpacity(
      this->DataPanel ? 0.01 * this->DataPanel->OpacitySlider()->value() : 0.5);
  }
}

void ChainMailMainWindow::UpdateActions()
{
  vtkChainMailSession* s = this->SessionObject;
  this->UndoAction->setEnabled(s->CanUndo());
  this->RedoAction->setEnabled(s->CanRedo());
  this->UndoAction->setText(s->CanUndo() ? "&Undo " + Q(s->GetUndoLabel()) : QString("&Undo"));
  this->RedoAction->setText(s->CanRedo() ? "&Redo " + Q(s->GetRedoLabel()) : QString("&Redo"));
  this->ResetAction->setEnabled(s->HasObject());
}

void ChainMailMainWindow::UpdateStatus()
{
  vtkChainMailSession* s = this->SessionObject;
  if (s->HasObject())
  {
    int dims[3];
    s->GetDimensions(dims);
    this->ElementsText->setText(QString("%1 elements (%2x%3x%4)")
                                  .arg(s->GetNumberOfElements())
                                  .arg(dims[0])
                                  .arg(dims[1])
                                  .arg(dims[2]));
  }
  else
  {
    this->ElementsText->setText("no object");
  }
  const auto& st = s->GetLastMoveStatistics();
  this->TimingText->setText(
    QString("move: deform %1 ms, geometry %2 ms, slices %3 ms, render %4 ms")
      .arg(st.DeformationMs, 0, 'f', 1)
      .arg(st.GeometryMs, 0, 'f', 1)
      .arg(st.SliceMs, 0, 'f', 1)
      .arg(st.RenderMs, 0, 'f', 1));
  this->FpsText->setText(QString("%1 fps").arg(this->Fps, 0, 'f', 0));
}

void ChainMailMainWindow::ScheduleRender(bool objectView)
{
  this->RenderObjectPending = this->RenderObjectPending || objectView;
  if (this->RenderPending)
  {
    return;
  }
  this->RenderPending = true;
  // One view per event-loop turn, so that input and timers run between the views.
  QTimer::singleShot(0, this,
    [this]()
    {
      this->RenderPending = false;
      const int views = this->RenderObjectPending ? 4 : 3;
      this->RenderObjectPending = false;
      for (int view = 0; view < views; ++view)
      {
        QTimer::singleShot(0, this,
          [this, view]()
          {
            double start = vtkTimerLog::GetUniversalTime();
            if (view < 3)
            {
              this->Slices[view]->RenderNow();
            }
            else if (!this->View3D->IsDragging())
            {
              // The surface's update is work (timed as such); the draw is OpenGL's.
              if (this->SessionObject->HasObject() && !this->View3D->IsPreparing())
              {
                this->View3D->GetHelper()->GetGeometryFilter()->Update();
                this->TimeHandler(start);
                start = vtkTimerLog::GetUniversalTime();
              }
              this->View3D->RenderNow();
              ++this->FramesThisSecond;
            }
            this->TimeHandler(start, true);
          });
      }
    });
}

void ChainMailMainWindow::RenderAll()
{
  double start = vtkTimerLog::GetUniversalTime();
  for (auto* view : this->Slices)
  {
    view->RenderNow();
  }
  if (!this->View3D->IsDragging())
  {
    this->View3D->RenderNow();
    ++this->FramesThisSecond;
  }
  this->TimeHandler(start, true);
}

void ChainMailMainWindow::TimeHandler(double start, bool render)
{
  const double ms = 1000.0 * (vtkTimerLog::GetUniversalTime() - start);
  this->LongestHandlerTime = std::max(this->LongestHandlerTime, ms);
  if (!render)
  {
    this->LongestWorkTime = std::max(this->LongestWorkTime, ms);
  }
}

void ChainMailMainWindow::Undo()
{
  const double start = vtkTimerLog::GetUniversalTime();
  const bool ok = this->SessionObject->Undo();
  this->View3D->GetGrabRepresentation()->ClearHover();
  this->TimeHandler(start);
  if (!ok && !this->SessionObject->GetLastError().empty())
  {
    this->ShowError("Undo", Q(this->SessionObject->GetLastError()));
  }
}

void ChainMailMainWindow::Redo()
{
  const double start = vtkTimerLog::GetUniversalTime();
  const bool ok = this->SessionObject->Redo();
  this->View3D->GetGrabRepresentation()->ClearHover();
  this->TimeHandler(start);
  if (!ok && !this->SessionObject->GetLastError().empty())
  {
    this->ShowError("Redo", Q(this->SessionObject->GetLastError()));
  }
}

//------------------------------------------------------------------------------
void ChainMailMainWindow::SetActiveView(int view)
{
  this->Active = std::min(std::max(view, 0), 3);
  for (int a = 0; a < 3; ++a)
  {
    this->Slices[a]->SetActive(a == this->Active);
  }
  if (this->Active == 3)
  {
    this->View3D->setFocus();
  }
  else
  {
    this->Slices[this->Active]->setFocus();
  }
  this->ScheduleRender();
}

void ChainMailMainWindow::SetSliceWindowLevel(double window, double level)
{
  for (auto* view : this->Slices)
  {
    if (window > 0.0)
    {
      view->SetWindowLevel(window, level);
    }
    else
    {
      view->AutoWindowLevel();
    }
  }
  this->ScheduleRender();
}

void ChainMailMainWindow::SetCursor(int i, int j, int k)
{
  this->Cursor[0] = i;
  this->Cursor[1] = j;
  this->Cursor[2] = k;
  for (auto* view : this->Slices)
  {
    view->SetCursor(this->Cursor);
  }
  this->Slices[0]->GetCursor(this->Cursor);
  this->ShowPlanesOnly();
  this->StatusText->setText(
    QString("cursor %1, %2, %3").arg(this->Cursor[0]).arg(this->Cursor[1]).arg(this->Cursor[2]));
  this->ScheduleRender();
}

void ChainMailMainWindow::StepSlice(int delta)
{
  int axis = this->Slices[this->Active == 3 ? 2 : this->Active]->Axis();
  int ijk[3] = { this->Cursor[0], this->Cursor[1], this->Cursor[2] };
  ijk[axis] += delta;
  this->SetCursor(ijk[0], ijk[1], ijk[2]);
}

void ChainMailMainWindow::ResetCamera()
{
  if (this->Active == 3)
  {
    this->View3D->ResetCamera();
  }
  else
  {
    this->Slices[this->Active]->ResetView();
  }
  this->ScheduleRender();
}

void ChainMailMainWindow::SetOverlayOpacity(double opacity)
{
  for (auto* view : this->Slices)
  {
    view->SetOverlayOpacity(opacity);
  }
  this->ScheduleRender();
}

bool ChainMailMainWindow::eventFilter(QObject* watched, QEvent* event)
{
  if (watched == this->View3D && event->type() == QEvent::MouseButtonPress)
  {
    this->Active = 3;
    for (auto* view : this->Slices)
    {
      view->SetActive(false);
    }
  }
  return QMainWindow::eventFilter(watched, event);
}

//------------------------------------------------------------------------------
// Tasks.

void ChainMailMainWindow::RunTask(vtkChainMailSessionTask* task, const Done& done)
{
  vtkSmartPointer<vtkChainMailSessionTask> held = task;
  if (task)
  {
    task->Delete(); // New...Task() handed us a reference
  }
  if (!held)
  {
    this->ShowError("Cannot start", Q(this->SessionObject->GetLastError()));
    if (done)
    {
      done(false);
    }
    return;
  }
  if (this->IsBusy())
  {
    this->ShowError(held->GetDescription().empty() ? "Busy" : Q(held->GetDescription()),
      "Another operation is running (" +
        (this->Running ? Q(this->Running->GetDescription()) : QString("preparing the 3D view")) +
        "); wait for it or cancel it.");
    if (done)
    {
      done(false);
    }
    return;
  }
  this->Running = held;
  this->RunningDone = done;
  this->TaskLabel->setText(Q(held->GetDescription()));
  this->TaskLabel->show();
  this->Progress->setValue(0);
  this->Progress->show();
  this->CancelButton->show();
  this->ProgressTimer.start();
  vtkChainMailSessionTask* raw = held;
  this->Worker = QThread::create([raw]() { raw->Run(); });
  connect(this->Worker, &QThread::finished, this, &ChainMailMainWindow::OnTaskFinished);
  this->Worker->start();
}

void ChainMailMainWindow::PollTask()
{
  if (this->Running)
  {
    this->Progress->setValue(static_cast<int>(1000 * this->Running->GetProgress()));
  }
}

void ChainMailMainWindow::CancelTask()
{
  if (this->Running)
  {
    this->Running->Abort();
    this->TaskLabel->setText(Q(this->Running->GetDescription()) + " (cancelling)");
  }
}

void ChainMailMainWindow::OnTaskFinished()
{
  double start = vtkTimerLog::GetUniversalTime();
  vtkSmartPointer<vtkChainMailSessionTask> task = this->Running;
  Done done = this->RunningDone;
  this->Running = nullptr;
  this->RunningDone = Done();
  this->Worker->deleteLater();
  this->Worker = nullptr;
  this->ProgressTimer.stop();
  this->TaskLabel->hide();
  this->Progress->hide();
  this->CancelButton->hide();
  bool ok = false;
  const bool superseded = this->Superseded;
  this->Superseded = false;
  if (task->GetState() == vtkChainMailSessionTask::ABORTED || superseded)
  {
    this->StatusText->setText(Q(task->GetDescription()) + ": cancelled; nothing changed");
  }
  else
  {
    ok = this->SessionObject->Commit(task);
    if (ok)
    {
      this->StatusText->setText(QString("%1: done in %2 s")
                                  .arg(Q(task->GetDescription()))
                                  .arg(task->GetRunMilliseconds() / 1000.0, 0, 'f', 2));
      QTimer::singleShot(
        0, this, [this]() { this->StoreRecentFiles(); }); // QSettings writes a file
    }
    else
    {
      std::string why =
        task->GetError().empty() ? this->SessionObject->GetLastError() : task->GetError();
      this->ShowError(Q(task->GetDescription()), Q(why));
    }
  }
  this->TimeHandler(start);
  this->ReleaseDroppedObjects();
  if (this->Preparer)
  {
    // Report once the new object can be drawn and dragged.
    this->PreparedDone = done;
    this->PreparedOk = ok;
    return;
  }
  emit this->TaskFinished(ok);
  if (done)
  {
    done(ok);
  }
  if (this->SegmentQueued && !this->IsBusy())
  {
    this->SegmentQueued = false;
    Done next = this->QueuedSegmentDone;
    this->QueuedSegmentDone = Done();
    this->Segment(next);
  }
}

void ChainMailMainWindow::ReleaseDroppedObjects()
{
  std::vector<vtkSmartPointer<vtkObjectBase>> dropped = this->SessionObject->TakeDroppedObjects();
  if (dropped.empty())
  {
    return;
  }
  // The views let go of them in the commit's events: these are the last references.
  QThread* releaser =
    QThread::create([objects = std::move(dropped)]() mutable { objects.clear(); });
  connect(releaser, &QThread::finished, releaser, &QObject::deleteLater);
  this->Releasers.erase(std::remove_if(this->Releasers.begin(), this->Releasers.end(),
                          [](const QPointer<QThread>& t) { return t.isNull(); }),
    this->Releasers.end());
  this->Releasers.emplace_back(releaser);
  releaser->start(QThread::LowPriority);
}

void ChainMailMainWindow::PrepareObjectView()
{
  if (!this->View3D->IsPreparing() || this->Preparer)
  {
    return;
  }
  this->TaskLabel->setText("Preparing the 3D view");
  this->TaskLabel->show();
  ChainMailObjectView* view = this->View3D;
  this->Preparer = QThread::create([view]() { view->PrepareGeometry(); });
  connect(this->Preparer, &QThread::finished, this, &ChainMailMainWindow::OnObjectViewPrepared);
  this->Preparer->start();
}

void ChainMailMainWindow::OnObjectViewPrepared()
{
  double start = vtkTimerLog::GetUniversalTime();
  this->Preparer->deleteLater();
  this->Preparer = nullptr;
  this->TaskLabel->hide();
  this->View3D->FinishObject();
  if (this->View3D->IsPreparing() ||
    (this->SessionObject->HasObject() && !this->View3D->GetGrabWidget()->GetEnabled()))
  {
    // Another object came meanwhile.
    this->PrepareObjectView();
  }
  this->TimeHandler(start);
  this->ScheduleRender();
  Done done = this->PreparedDone;
  this->PreparedDone = Done();
  if (!this->Preparer)
  {
    emit this->TaskFinished(this->PreparedOk);
    if (done)
    {
      done(this->PreparedOk);
    }
  }
  else
  {
    this->PreparedDone = done;
  }
}

//------------------------------------------------------------------------------
// Operations.

void ChainMailMainWindow::OpenScan(const QString& path, const Done& done)
{
  std::string series;
  QFileInfo info(path);
  if (info.isDir())
  {
    std::vector<std::string> list;
    std::string why;
    if (!vtkChainMailSession::ListSeries(S(path), list, why))
    {
      this->ShowError("Open DICOM folder", Q(why));
      if (done)
      {
        done(false);
      }
      return;
    }
    if (list.size() > 1)
    {
      QStringList choices;
      for (const auto& entry : list)
      {
        QStringList fields = Q(entry).split('\t');
        choices << QString("%1 %2 (%3 files) %4")
                     .arg(fields.value(1), fields.value(2), fields.value(3), fields.value(0));
      }
      int pick = this->ReporterObject->Choose(this, "DICOM series", "Series to open:", choices, 0);
      if (pick < 0)
      {
        if (done)
        {
          done(false);
        }
        return;
      }
      series = S(Q(list[pick]).section('\t', 0, 0));
    }
  }
  this->RunTask(this->SessionObject->NewLoadScanTask(S(path), series), done);
}

void ChainMailMainWindow::OpenLabels(const QString& path, const Done& done)
{
  this->RunTask(this->SessionObject->NewLoadLabelsTask(S(path)), done);
}

bool ChainMailMainWindow::OpenTissues(const QString& path)
{
  double start = vtkTimerLog::GetUniversalTime();
  bool ok = this->SessionObject->LoadTissueTable(S(path));
  if (!ok && this->SessionObject->GetLastError().find("violat") != std::string::npos &&
    this->ReporterObject->Ask(this, "Tissue table",
      Q(this->SessionObject->GetLastError()) + "\n\nReturn the object to rest and apply the table?",
      false))
  {
    ok = this->SessionObject->LoadTissueTable(S(path), true);
  }
  this->TimeHandler(start);
  if (!ok)
  {
    this->ShowError("Open tissue table", Q(this->SessionObject->GetLastError()));
  }
  else
  {
    this->StoreRecentFiles();
  }
  return ok;
}

void ChainMailMainWindow::OpenSession(const QString& path, const Done& done)
{
  this->RunTask(this->SessionObject->NewOpenSessionTask(S(path)), done);
}

void ChainMailMainWindow::BuildObject(const Done& done)
{
  this->BuildSettingsPanel->Apply();
  this->RunTask(this->SessionObject->NewBuildTask(), done);
}

void ChainMailMainWindow::Segment(const Done& done)
{
  if (this->IsSegmenting())
  {
    if (this->SegmentQueued && this->QueuedSegmentDone)
    {
      this->QueuedSegmentDone(false); // superseded before it started
    }
    this->SegmentQueued = true;
    this->QueuedSegmentDone = done;
    this->Superseded = true;
    this->CancelTask();
    return;
  }
  this->RunTask(this->SessionObject->NewSegmentTask(), done);
}

bool ChainMailMainWindow::IsSegmenting() const
{
  return this->Running && this->Running->GetKind() == vtkChainMailSessionTask::SEGMENT;
}

bool ChainMailMainWindow::ConfirmOverwrite(const QString& path, bool& overwrite)
{
  overwrite = false;
  if (!this->SessionObject->IsInputFile(S(path)))
  {
    return true;
  }
  overwrite = this->ReporterObject->Ask(this, "Replace a file the viewer read?",
    path + " was read by this session. Replace it?", false);
  return overwrite;
}

void ChainMailMainWindow::SaveSession(const QString& path, const Done& done)
{
  bool overwrite = false;
  if (!this->ConfirmOverwrite(path, overwrite))
  {
    if (done)
    {
      done(false);
    }
    return;
  }
  this->RunTask(this->SessionObject->NewSaveSessionTask(S(path), overwrite), done);
}

void ChainMailMainWindow::SaveObject(const QString& path, const Done& done)
{
  bool overwrite = false;
  if (!this->ConfirmOverwrite(path, overwrite))
  {
    if (done)
    {
      done(false);
    }
    return;
  }
  this->RunTask(this->SessionObject->NewSaveObjectTask(S(path), overwrite), done);
}

void ChainMailMainWindow::SaveDeformedScan(const QString& path, const Done& done)
{
  bool overwrite = false;
  if (!this->ConfirmOverwrite(path, overwrite))
  {
    if (done)
    {
      done(false);
    }
    return;
  }
  this->RunTask(this->SessionObject->NewSaveDeformedScanTask(S(path), overwrite), done);
}

void ChainMailMainWindow::SaveLabels(const QString& path, const Done& done)
{
  bool overwrite = false;
  if (!this->ConfirmOverwrite(path, overwrite))
  {
    if (done)
    {
      done(false);
    }
    return;
  }
  this->RunTask(this->SessionObject->NewSaveLabelsTask(S(path), overwrite), done);
}

bool ChainMailMainWindow::PlayMoves(const QString& path)
{
  double start = vtkTimerLog::GetUniversalTime();
  if (!this->SessionObject->PlayMovesFile(S(path)))
  {
    this->ShowError("Play moves", Q(this->SessionObject->GetLastError()));
    return false;
  }
  // A script's next step (a screenshot) shows the slices complete: the queued part of the
  // deformed scan now, not in idle time.
  if (this->SessionObject->IsDeformedImagePending())
  {
    while (this->SessionObject->ContinueDeformedImage())
    {
    }
    this->UpdateSliceImages();
  }
  double played = vtkTimerLog::GetUniversalTime();
  this->RenderAll();
  if (this->Options.Quit)
  {
    // Scripted runs print the timing line of `chainmail deform --stats`, viewer style.
    const auto& st = this->SessionObject->GetLastMoveStatistics();
    std::cout << "ChainMailViewer: played " << S(path)
              << ": elements=" << this->SessionObject->GetNumberOfElements()
              << " play_ms=" << 1000.0 * (played - start)
              << " last_move: deform_ms=" << st.DeformationMs << " slices_ms=" << st.SliceMs
              << " moved=" << st.MovedCount << " slice_voxels=" << st.SliceVoxels
              << " render_ms=" << 1000.0 * (vtkTimerLog::GetUniversalTime() - played) << std::endl;
  }
  return true;
}

namespace
{
// The same file: device and inode (stat follows links), so links and other spellings match.
bool SameFile(const std::string& a, const std::string& b)
{
  struct stat sa, sb;
  return !a.empty() && !b.empty() && ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 &&
    sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

// The project's one write-then-rename (vtkChainMailOutputFile): a staging folder beside the
// file, removed on failure and on SIGINT / SIGTERM / SIGHUP.
bool WriteAtomically(const std::string& path, const QByteArray& bytes, std::string& why)
{
  const std::string text(bytes.constData(), static_cast<size_t>(bytes.size()));
  if (vtkChainMailOutputFile::WriteText(path, text, why))
  {
    return true;
  }
  if (why.empty())
  {
    why = std::strerror(errno);
  }
  return false;
}
}

bool ChainMailMainWindow::IsInputFile(const QString& path) const
{
  const std::string p = S(path);
  const ChainMailViewerOptions& o = this->Options;
  for (const std::string& input : { o.Scan, o.Labels, o.Tissues, o.Session, o.Play,
         this->SessionObject->GetScanPath(), this->SessionObject->GetLabelsPath(),
         this->SessionObject->GetTissueTablePath(), this->SessionObject->GetSessionPath() })
  {
    if (SameFile(p, input))
    {
      return true;
    }
  }
  return this->SessionObject->IsInputFile(p);
}

bool ChainMailMainWindow::SaveScreenshot(const QString& path, QString* why)
{
  auto fail = [&](const QString& reason)
  {
    if (why)
    {
      *why = "cannot write the screenshot " + path + ": " + reason;
    }
    return false;
  };
  if (path.isEmpty())
  {
    return fail("no file name given");
  }
  if (this->IsInputFile(path))
  {
    return fail("it is a file the viewer read (scan, labels, tissue table, session or moves); "
                "choose another name");
  }
  this->RenderAll();
  const QImage image = this->grab().toImage();
  QByteArray bytes;
  QBuffer buffer(&bytes);
  if (image.isNull() || !buffer.open(QIODevice::WriteOnly) || !image.save(&buffer, "PNG"))
  {
    return fail("the window could not be captured");
  }
  std::string reason;
  if (!WriteAtomically(S(path), bytes, reason))
  {
    return fail(Q(reason));
  }
  return true;
}

//------------------------------------------------------------------------------
// Start-up: session, or scan + labels + table + build, then --play, --screenshot, --quit.

void ChainMailMainWindow::Start(const ChainMailViewerOptions& options)
{
  this->Options = options;
  if (options.Width > 0)
  {
    this->resize(options.Width, options.Height);
  }
  QTimer::singleShot(0, this, [this]() { this->StartChain(); });
}

void ChainMailMainWindow::StartChain()
{
  ChainMailViewerOptions& o = this->Options;
  const char* panels[] = { "data", "segment", "tissues", "build", "deform" };
  for (int n = 0; n < 5; ++n)
  {
    if (o.Panel == panels[n])
    {
      this->Tabs->setCurrentIndex(n);
    }
  }
  const char* colors[] = { "tissue", "intensity", "displacement", "solid" };
  for (int n = 0; n < 4; ++n)
  {
    if (o.Color == colors[n])
    {
      this->DeformationPanel->ColorMode()->setCurrentIndex(n);
    }
  }
  if (!o.Session.empty())
  {
    this->OpenSession(Q(o.Session), [this](bool ok) { this->FinishStart(ok); });
    return;
  }
  std::string scan = o.Scan, labels = o.Labels, tissues = o.Tissues;
  if (o.OpenDefault())
  {
    std::string why;
    if (!vtkChainMailSession::FindDefaultDataset(scan, labels, tissues, why))
    {
      this->ShowError("Default dataset", Q(why));
      this->FinishStart(false);
      return;
    }
    if (!o.Labels.empty())
    {
      labels = o.Labels;
    }
    if (!o.Tissues.empty())
    {
      tissues = o.Tissues;
    }
  }
  vtkChainMailSession::BuildSettings build = this->SessionObject->GetBuildSettings();
  if (o.Stride > 0)
  {
    build.Stride[0] = build.Stride[1] = build.Stride[2] = o.Stride;
    build.TargetElementCount = 0;
  }
  this->SessionObject->SetBuildSettings(build);
  this->BuildSettingsPanel->Refresh();
  this->OpenScan(Q(scan),
    [this, labels, tissues](bool ok)
    {
      if (!ok)
      {
        this->FinishStart(false);
        return;
      }
      if (!tissues.empty() && !this->OpenTissues(Q(tissues)))
      {
        this->StartupOk = false;
      }
      if (labels.empty())
      {
        this->StatusText->setText("Scan loaded: segment it or open a label map, then build.");
        this->FinishStart(this->StartupOk);
        return;
      }
      this->OpenLabels(Q(labels),
        [this](bool labelsOk)
        {
          if (!labelsOk)
          {
            this->FinishStart(false);
            return;
          }
          this->RunTask(this->SessionObject->NewBuildTask(),
            [this](bool built)
            {
              if (built)
              {
                this->View3D->ResetCamera();
              }
              this->FinishStart(built && this->StartupOk);
            });
        });
    });
}

void ChainMailMainWindow::FinishStart(bool ok)
{
  this->StartupOk = this->StartupOk && ok;
  bool played = true;
  if (ok && !this->Options.Play.empty())
  {
    played = this->PlayMoves(Q(this->Options.Play));
    this->StartupOk = played && this->StartupOk;
  }
  this->RenderAll();
  QString why;
  // A script whose moves failed part-way gets no picture: it would show a state the script
  // did not ask for.
  if (played && !this->Options.Screenshot.empty() &&
    !this->SaveScreenshot(Q(this->Options.Screenshot), &why))
  {
    this->ShowError("Screenshot", why);
    this->StartupOk = false;
  }
  this->StartupComplete = true;
  emit this->StartupFinished(this->StartupOk);
}

//------------------------------------------------------------------------------
// Idle relaxation.

void ChainMailMainWindow::RelaxTick()
{
  vtkChainMailSession* s = this->SessionObject;
  if (!s->GetRelaxationPlaying() || !s->HasObject() || this->IsBusy())
  {
    return;
  }
  double start = vtkTimerLog::GetUniversalTime();
  int sweeps = s->RelaxStep(30.0);
  if (!s->GetRelaxationPlaying())
  {
    this->DeformationPanel->Refresh();
  }
  if (sweeps > 0)
  {
    this->RenderAll();
  }
  this->TimeHandler(start);
}

//------------------------------------------------------------------------------
// Drops and closing.

void ChainMailMainWindow::dragEnterEvent(QDragEnterEvent* event)
{
  if (event->mimeData()->hasUrls())
  {
    event->acceptProposedAction();
  }
}

void ChainMailMainWindow::dropEvent(QDropEvent* event)
{
  const QList<QUrl> urls = event->mimeData()->urls();
  if (urls.isEmpty() || !urls.first().isLocalFile())
  {
    return;
  }
  event->acceptProposedAction();
  this->OpenPath(urls.first().toLocalFile(), true);
}

void ChainMailMainWindow::OpenPath(const QString& path, bool askKind)
{
  QString lower = path.toLower();
  if (lower.endsWith(".json") || lower.endsWith(".txt"))
  {
    int pick = this->ReporterObject->Choose(this, "Open " + QFileInfo(path).fileName(),
      "Open the file as:", { "Tissue table", "Session" }, 0);
    if (pick == 0)
    {
      this->OpenTissues(path);
    }
    else if (pick == 1)
    {
      this->OpenSession(path);
    }
    return;
  }
  int pick = 0;
  if (askKind && this->SessionObject->GetScan())
  {
    pick = this->ReporterObject->Choose(this, "Open " + QFileInfo(path).fileName(),
      "Open the image as:", { "Image (a new scan)", "Segmentation (labels of this scan)" }, 0);
  }
  if (pick == 0)
  {
    this->OpenScan(path);
  }
  else if (pick == 1)
  {
    this->OpenLabels(path);
  }
}

void ChainMailMainWindow::closeEvent(QCloseEvent* event)
{
  this->CancelTask();
  if (this->Worker)
  {
    this->Worker->wait();
  }
  this->StoreRecentFiles();
  event->accept();
}
