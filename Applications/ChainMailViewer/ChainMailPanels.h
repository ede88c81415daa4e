// The viewer's side panels. Each edits the session's settings through its public calls and
// asks the window to run the long operations; Refresh() shows the session's current state.
#ifndef ChainMailPanels_h
#define ChainMailPanels_h

#include <QWidget>

class ChainMailMainWindow;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QListWidget;
class QPushButton;
class QRadioButton;
class QSlider;
class QSpinBox;
class QTableWidget;
class QTimer;
class vtkChainMailSession;

class ChainMailPanel : public QWidget
{
  Q_OBJECT
public:
  ChainMailPanel(ChainMailMainWindow* window, QWidget* parent = nullptr);
  virtual void Refresh() {}

protected:
  vtkChainMailSession* Session() const;
  ChainMailMainWindow* Window;
};

// Files: the scan, the labels, the table; the overlay's opacity.
class ChainMailDataPanel : public ChainMailPanel
{
  Q_OBJECT
public:
  explicit ChainMailDataPanel(ChainMailMainWindow* window, QWidget* parent = nullptr);
  void Refresh() override;
  QSlider* OpacitySlider() const { return this->Opacity; }
  // Slice window/level: full range, CT soft tissue (W400/L40), CT bone (W2000/L500).
  QComboBox* WindowLevelChoice() const { return this->WindowLevel; }

private:
  QLabel* ScanText;
  QComboBox* WindowLevel;
  QLabel* LabelsText;
  QLabel* TissuesText;
  QSlider* Opacity;
};

// Segmentation: thresholds, CT preset, Otsu, region growing from a seed clicked on a slice;
// live preview.
class ChainMailSegmentationPanel : public ChainMailPanel
{
  Q_OBJECT
public:
  explicit ChainMailSegmentationPanel(ChainMailMainWindow* window, QWidget* parent = nullptr);
  void Refresh() override;

  // vtkChainMailScanSegmentation::Methods.
  void SetMethod(int method);
  void SetThresholds(const QList<QVector<double>>& rules); // {lo, hi, label} each
  void SetSeedRange(double lower, double upper);
  void SetSeed(int i, int j, int k);
  bool PickingSeed() const;
  void SetPickingSeed(bool on);
  void SetLivePreview(bool on);
  // Copy the widgets into the session's settings and segment (preview or button).
  void Apply();

private:
  void SettingsEdited();

  QComboBox* Method;
  QTableWidget* Rules;
  QSpinBox* OtsuCount;
  QSpinBox* SeedIndex[3];
  QDoubleSpinBox* SeedLower;
  QDoubleSpinBox* SeedUpper;
  QSpinBox* SeedLabel;
  QCheckBox* PickSeed;
  QDoubleSpinBox* Smoothing;
  QCheckBox* FillHoles;
  QCheckBox* Largest;
  QCheckBox* LivePreview;
  QTimer* PreviewTimer;
  bool Updating = false;
};

// The tissue table: one row per tissue, edits applied to the live object.
class ChainMailTissuePanel : public ChainMailPanel
{
  Q_OBJECT
public:
  explicit ChainMailTissuePanel(ChainMailMainWindow* window, QWidget* parent = nullptr);
  void Refresh() override;
  QTableWidget* Table() const { return this->Rows; }

private:
  void CellEdited(int row, int column);
  void ApplyCell(int row, int column);
  void PickColor(int row);

  QTableWidget* Rows;
  bool Updating = false;
  bool Handling = false;
};

// Build settings: stride or target count, crop box or the labels' bounding box.
class ChainMailBuildPanel : public ChainMailPanel
{
  Q_OBJECT
public:
  explicit ChainMailBuildPanel(ChainMailMainWindow* window, QWidget* parent = nullptr);
  void Refresh() override;
  void Apply(); // widgets -> session settings

private:
  QRadioButton* UseStride;
  QRadioButton* UseTarget;
  QSpinBox* Stride;
  QSpinBox* Target; // thousands of elements
  QCheckBox* CropLabels;
  QCheckBox* UseCrop;
  QSpinBox* Crop[6];
  QLabel* Info;
};

// Deformation: render and colour modes, relaxation, obstacles, pins, reset.
class ChainMailDeformPanel : public ChainMailPanel
{
  Q_OBJECT
public:
  explicit ChainMailDeformPanel(ChainMailMainWindow* window, QWidget* parent = nullptr);
  void Refresh() override;
  QComboBox* RenderMode() const { return this->Mode; }
  QComboBox* ColorMode() const { return this->Colors; }
  QPushButton* PlayButton() const { return this->Play; }
  QPushButton* Scalpel() const { return this->ScalpelButton; }
  // The line under the buttons: what a left-button drag in the 3D view does now.
  QLabel* Hint() const { return this->HintText; }
  // Add a sphere / plane obstacle beside the object.
  bool AddSphere();
  bool AddPlane();

private:
  void ObstacleSelected();
  void ObstacleEdited();

  QComboBox* Mode;
  QComboBox* Colors;
  QPushButton* Play;
  QSpinBox* Rate;
  QListWidget* Obstacles;
  QDoubleSpinBox* Center[3];
  QDoubleSpinBox* Radius;
  QDoubleSpinBox* Normal[3];
  QLabel* PinsText;
  QPushButton* ScalpelButton;
  QLabel* HintText;
  bool Updating = false;
};

#endif
