#include "ChainMailPanels.h"

#include "ChainMailMainWindow.h"
#include "ChainMailObjectView.h"
#include "ChainMailViewerReporter.h"

#include "vtkChainMailFilter.h"
#include "vtkChainMailGeometryFilter.h"
#include "vtkChainMailRenderHelper.h"
#include "vtkChainMailScanSegmentation.h"
#include "vtkChainMailSession.h"
#include "vtkChainMailTissueTable.h"
#include "vtkImageData.h"
#include "vtkStructuredGrid.h"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QRadioButton>
#include <QSlider>
#include <QSpinBox>
#include <QTableWidget>
#include <QTimer>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace
{
QString Q(const std::string& s)
{
  return QString::fromStdString(s);
}

QDoubleSpinBox* NumberBox(double lo, double hi, double value, int decimals, QWidget* parent)
{
  auto* box = new QDoubleSpinBox(parent);
  box->setRange(lo, hi);
  box->setDecimals(decimals);
  box->setValue(value);
  box->setKeyboardTracking(false);
  return box;
}

// "0.8" or "0.8, 0.8, 0.9" -> 3 values; false for anything else.
bool ParseTriple(const QString& text, double out[3])
{
  QStringList parts = text.split(',', Qt::SkipEmptyParts);
  if (parts.size() != 1 && parts.size() != 3)
  {
    return false;
  }
  for (int c = 0; c < 3; ++c)
  {
    bool ok = false;
    out[c] = parts[parts.size() == 1 ? 0 : c].trimmed().toDouble(&ok);
    if (!ok)
    {
      return false;
    }
  }
  return true;
}

QString Triple(const double v[3])
{
  if (v[0] == v[1] && v[1] == v[2])
  {
    return QString::number(v[0]);
  }
  return QString("%1, %2, %3").arg(v[0]).arg(v[1]).arg(v[2]);
}
}

ChainMailPanel::ChainMailPanel(ChainMailMainWindow* window, QWidget* parent)
  : QWidget(parent)
  , Window(window)
{
}

vtkChainMailSession* ChainMailPanel::Session() const
{
  return this->Window->Session();
}

//------------------------------------------------------------------------------
ChainMailDataPanel::ChainMailDataPanel(ChainMailMainWindow* window, QWidget* parent)
  : ChainMailPanel(window, parent)
{
  auto* layout = new QFormLayout(this);
  this->ScanText = new QLabel(this);
  this->LabelsText = new QLabel(this);
  this->TissuesText = new QLabel(this);
  for (QLabel* l : { this->ScanText, this->LabelsText, this->TissuesText })
  {
    l->setWordWrap(true);
    l->setTextInteractionFlags(Qt::TextSelectableByMouse);
  }
  layout->addRow("Scan:", this->ScanText);
  layout->addRow("Labels:", this->LabelsText);
  layout->addRow("Tissues:", this->TissuesText);
  this->Opacity = new QSlider(Qt::Horizontal, this);
  this->Opacity->setRange(0, 100);
  this->Opacity->setValue(40);
  layout->addRow("Label opacity:", this->Opacity);
  this->WindowLevel = new QComboBox(this);
  this->WindowLevel->addItems(
    { "Full range", "CT soft tissue (W400 L40)", "CT bone (W2000 L500)" });
  layout->addRow("Slice window:", this->WindowLevel);
  connect(this->WindowLevel, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
    [this](int n)
    {
      const double presets[3][2] = { { 0, 0 }, { 400, 40 }, { 2000, 500 } };
      this->Window->SetSliceWindowLevel(presets[n][0], presets[n][1]);
    });
  connect(this->Opacity, &QSlider::valueChanged, this,
    [this](int v) { this->Window->SetOverlayOpacity(0.01 * v); });
  layout->addRow(new QLabel("Open files from the File menu or drop them on the window.", this));
  this->Refresh();
}

void ChainMailDataPanel::Refresh()
{
  vtkChainMailSession* s = this->Session();
  vtkImageData* scan = s->GetScan();
  if (scan)
  {
    int d[3];
    scan->GetDimensions(d);
    double sp[3];
    scan->GetSpacing(sp);
    this->ScanText->setText(QString("%1\n%2 x %3 x %4 voxels, %5 x %6 x %7 mm")
                              .arg(Q(s->GetScanPath()))
                              .arg(d[0])
                              .arg(d[1])
                              .arg(d[2])
                              .arg(sp[0])
                              .arg(sp[1])
                              .arg(sp[2]));
  }
  else
  {
    this->ScanText->setText("(none)");
  }
  QString labels = "(none)";
  if (s->GetLabels())
  {
    labels = s->GetLabelsSource() == "file" ? Q(s->GetLabelsPath()) : QString("segmentation");
    QStringList counts;
    for (const auto& c : s->GetLabelCounts())
    {
      counts << QString("%1: %2").arg(c.first).arg(c.second);
    }
    labels += "\n" + counts.join(", ");
  }
  this->LabelsText->setText(labels);
  this->TissuesText->setText(QString("%1 tissues %2")
                               .arg(s->GetTissueTable()->GetNumberOfTissues())
                               .arg(Q(s->GetTissueTablePath())));
}

//------------------------------------------------------------------------------
ChainMailSegmentationPanel::ChainMailSegmentationPanel(ChainMailMainWindow* window, QWidget* parent)
  : ChainMailPanel(window, parent)
{
  auto* layout = new QVBoxLayout(this);
  auto* form = new QFormLayout();
  layout->addLayout(form);
  this->Method = new QComboBox(this);
  this->Method->addItem("Threshold ranges", vtkChainMailScanSegmentation::THRESHOLDS);
  this->Method->addItem(
    "CT preset (fat, soft tissue, bone)", vtkChainMailScanSegmentation::CT_PRESET);
  this->Method->addItem("Otsu (MR)", vtkChainMailScanSegmentation::OTSU);
  this->Method->addItem(
    "Region growing from a seed", vtkChainMailScanSegmentation::CONNECTED_THRESHOLD);
  this->Method->addItem(
    "Confidence connected from a seed", vtkChainMailScanSegmentation::CONFIDENCE_CONNECTED);
  form->addRow("Method:", this->Method);

  this->Rules = new QTableWidget(0, 3, this);
  this->Rules->setHorizontalHeaderLabels({ "from", "below", "label" });
  this->Rules->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  this->Rules->setMaximumHeight(120);
  layout->addWidget(
    new QLabel("Threshold rules (lo <= value < hi gets the label; later rules win):", this));
  layout->addWidget(this->Rules);
  auto* ruleButtons = new QHBoxLayout();
  auto* addRule = new QPushButton("Add rule", this);
  auto* removeRule = new QPushButton("Remove rule", this);
  ruleButtons->addWidget(addRule);
  ruleButtons->addWidget(removeRule);
  layout->addLayout(ruleButtons);
  connect(addRule, &QPushButton::clicked, this,
    [this]()
    {
      int row = this->Rules->rowCount();
      this->Rules->insertRow(row);
      this->Rules->setItem(row, 0, new QTableWidgetItem("0"));
      this->Rules->setItem(row, 1, new QTableWidgetItem("100"));
      this->Rules->setItem(row, 2, new QTableWidgetItem(QString::number(row + 1)));
    });
  connect(removeRule, &QPushButton::clicked, this,
    [this]()
    {
      if (this->Rules->rowCount() > 0)
      {
        this->Rules->removeRow(
          this->Rules->currentRow() >= 0 ? this->Rules->currentRow() : this->Rules->rowCount() - 1);
        this->SettingsEdited();
      }
    });
  connect(
    this->Rules, &QTableWidget::cellChanged, this, [this](int, int) { this->SettingsEdited(); });

  auto* form2 = new QFormLayout();
  layout->addLayout(form2);
  this->OtsuCount = new QSpinBox(this);
  this->OtsuCount->setRange(1, 8);
  this->OtsuCount->setValue(2);
  form2->addRow("Otsu thresholds:", this->OtsuCount);
  auto* seedRow = new QHBoxLayout();
  for (auto*& box : this->SeedIndex)
  {
    box = new QSpinBox(this);
    box->setRange(0, 100000);
    seedRow->addWidget(box);
    connect(box, QOverload<int>::of(&QSpinBox::valueChanged), this,
      [this](int) { this->SettingsEdited(); });
  }
  form2->addRow("Seed (i j k):", seedRow);
  this->PickSeed = new QCheckBox("Click on a slice sets the seed", this);
  form2->addRow(this->PickSeed);
  this->SeedLower = NumberBox(-1e6, 1e6, 0, 1, this);
  this->SeedUpper = NumberBox(-1e6, 1e6, 100, 1, this);
  form2->addRow("Seed range from:", this->SeedLower);
  form2->addRow("to:", this->SeedUpper);
  this->SeedLabel = new QSpinBox(this);
  this->SeedLabel->setRange(1, 65535);
  form2->addRow("Seed label:", this->SeedLabel);
  this->Smoothing = NumberBox(0, 100, 0, 2, this);
  form2->addRow("Smoothing sigma (mm):", this->Smoothing);
  this->FillHoles = new QCheckBox("Fill holes", this);
  this->Largest = new QCheckBox("Keep the largest component", this);
  form2->addRow(this->FillHoles);
  form2->addRow(this->Largest);
  this->LivePreview = new QCheckBox("Live preview on the slices", this);
  this->LivePreview->setChecked(true);
  form2->addRow(this->LivePreview);
  auto* segment = new QPushButton("Segment", this);
  auto* build = new QPushButton("Build the object from these labels", this);
  layout->addWidget(segment);
  layout->addWidget(build);
  layout->addStretch(1);
  connect(segment, &QPushButton::clicked, this, [this]() { this->Apply(); });
  connect(build, &QPushButton::clicked, this, [this]() { this->Window->BuildObject(); });

  this->PreviewTimer = new QTimer(this);
  this->PreviewTimer->setSingleShot(true);
  this->PreviewTimer->setInterval(250);
  connect(this->PreviewTimer, &QTimer::timeout, this,
    [this]()
    {
      // A running segmentation is replaced (Segment cancels it); other tasks are waited for.
      if (this->Window->IsBusy() && !this->Window->IsSegmenting())
      {
        this->PreviewTimer->start(); // after the running task
        return;
      }
      this->Apply();
    });
  connect(this->Method, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
    [this](int) { this->SettingsEdited(); });
  for (QDoubleSpinBox* box : { this->SeedLower, this->SeedUpper, this->Smoothing })
  {
    connect(box, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
      [this](double) { this->SettingsEdited(); });
  }
  for (QSpinBox* box : { this->OtsuCount, this->SeedLabel })
  {
    connect(box, QOverload<int>::of(&QSpinBox::valueChanged), this,
      [this](int) { this->SettingsEdited(); });
  }
  for (QCheckBox* box : { this->FillHoles, this->Largest })
  {
    connect(box, &QCheckBox::toggled, this, [this](bool) { this->SettingsEdited(); });
  }
}

void ChainMailSegmentationPanel::Refresh()
{
  vtkImageData* scan = this->Session()->GetScan();
  if (!scan)
  {
    return;
  }
  this->Updating = true;
  int d[3];
  scan->GetDimensions(d);
  for (int a = 0; a < 3; ++a)
  {
    this->SeedIndex[a]->setMaximum(std::max(d[a] - 1, 0));
  }
  this->Updating = false;
}

void ChainMailSegmentationPanel::SetMethod(int method)
{
  int index = this->Method->findData(method);
  if (index >= 0)
  {
    this->Method->setCurrentIndex(index);
  }
}

void ChainMailSegmentationPanel::SetThresholds(const QList<QVector<double>>& rules)
{
  this->Updating = true;
  this->Rules->setRowCount(0);
  for (const auto& r : rules)
  {
    int row = this->Rules->rowCount();
    this->Rules->insertRow(row);
    for (int c = 0; c < 3 && c < r.size(); ++c)
    {
      this->Rules->setItem(row, c, new QTableWidgetItem(QString::number(r[c])));
    }
  }
  this->Updating = false;
  this->SettingsEdited();
}

void ChainMailSegmentationPanel::SetSeedRange(double lower, double upper)
{
  this->SeedLower->setValue(lower);
  this->SeedUpper->setValue(upper);
}

void ChainMailSegmentationPanel::SetSeed(int i, int j, int k)
{
  this->Updating = true;
  this->SeedIndex[0]->setValue(i);
  this->SeedIndex[1]->setValue(j);
  this->SeedIndex[2]->setValue(k);
  this->Updating = false;
  this->SettingsEdited();
}

bool ChainMailSegmentationPanel::PickingSeed() const
{
  return this->PickSeed->isChecked();
}

void ChainMailSegmentationPanel::SetPickingSeed(bool on)
{
  this->PickSeed->setChecked(on);
}

void ChainMailSegmentationPanel::SetLivePreview(bool on)
{
  this->LivePreview->setChecked(on);
}

void ChainMailSegmentationPanel::SettingsEdited()
{
  if (!this->Updating && this->LivePreview->isChecked() && this->Session()->GetScan())
  {
    this->PreviewTimer->start();
  }
}

void ChainMailSegmentationPanel::Apply()
{
  this->PreviewTimer->stop();
  vtkChainMailSession::SegmentationSettings s;
  s.Method = this->Method->currentData().toInt();
  for (int row = 0; row < this->Rules->rowCount(); ++row)
  {
    vtkChainMailSession::Threshold t;
    auto cell = [&](int c)
    {
      QTableWidgetItem* item = this->Rules->item(row, c);
      return item ? item->text().toDouble() : 0.0;
    };
    t.Lower = cell(0);
    t.Upper = cell(1);
    t.Label = static_cast<int>(cell(2));
    s.Thresholds.push_back(t);
  }
  s.NumberOfOtsuThresholds = this->OtsuCount->value();
  for (int a = 0; a < 3; ++a)
  {
    s.Seed[a] = this->SeedIndex[a]->value();
  }
  s.SeedLower = this->SeedLower->value();
  s.SeedUpper = this->SeedUpper->value();
  s.SeedLabel = this->SeedLabel->value();
  s.SmoothingSigma = this->Smoothing->value();
  s.FillHoles = this->FillHoles->isChecked();
  s.KeepLargestComponent = this->Largest->isChecked();
  this->Session()->SetSegmentationSettings(s);
  this->Window->Segment();
}

//------------------------------------------------------------------------------
namespace
{
enum TissueColumns
{
  ColLabel = 0,
  ColName,
  ColColor,
  ColAnchored, // issue 14: every element of the tissue pinned; up front, where it is seen
  ColCompression,
  ColStretch,
  ColShear,
  ColElasticCompression,
  ColElasticStretch,
  ColElasticShear,
  ColRelaxation,
  ColCount
};
}

ChainMailTissuePanel::ChainMailTissuePanel(ChainMailMainWindow* window, QWidget* parent)
  : ChainMailPanel(window, parent)
{
  auto* layout = new QVBoxLayout(this);
  this->Rows = new QTableWidget(0, ColCount, this);
  this->Rows->setHorizontalHeaderLabels({ "label", "name", "colour", "anchored", "compression",
    "stretch", "shear", "elastic compr.", "elastic stretch", "elastic shear", "relaxation" });
  this->Rows->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  layout->addWidget(
    new QLabel("Edits apply to the live object. Limits: one ratio, or i, j, k.", this));
  layout->addWidget(this->Rows, 1);
  connect(this->Rows, &QTableWidget::cellChanged, this, &ChainMailTissuePanel::CellEdited);
  connect(this->Rows, &QTableWidget::cellDoubleClicked, this,
    [this](int row, int column)
    {
      if (column == ColColor)
      {
        this->PickColor(row);
      }
    });
  auto* buttons = new QGridLayout();
  layout->addLayout(buttons);
  auto addButton = [&](const QString& text, int r, int c, auto slot)
  {
    auto* b = new QPushButton(text, this);
    buttons->addWidget(b, r, c);
    connect(b, &QPushButton::clicked, this, slot);
  };
  addButton("Add tissue", 0, 0,
    [this]()
    {
      vtkChainMailTissueTable* table = this->Session()->GetTissueTable();
      int label = 1;
      while (table->FindTissue(label))
      {
        ++label;
      }
      vtkChainMailTissueTable::Tissue t;
      t.Label = label;
      t.Name = "tissue " + std::to_string(label);
      if (!this->Session()->SetTissue(t))
      {
        this->Window->Reporter()->Error(this, "Add tissue", Q(this->Session()->GetLastError()));
      }
    });
  addButton("Remove tissue", 0, 1,
    [this]()
    {
      int row = this->Rows->currentRow();
      if (row >= 0 &&
        !this->Session()->RemoveTissue(this->Rows->item(row, ColLabel)->text().toInt()))
      {
        this->Window->Reporter()->Error(this, "Remove tissue", Q(this->Session()->GetLastError()));
      }
    });
  addButton("Load JSON...", 1, 0,
    [this]()
    {
      QString path = QFileDialog::getOpenFileName(
        this, "Load tissue table", QString(), "Tissue tables (*.json)");
      if (!path.isEmpty())
      {
        this->Window->OpenTissues(path);
      }
    });
  addButton("Save JSON...", 1, 1,
    [this]()
    {
      QString path = QFileDialog::getSaveFileName(
        this, "Save tissue table", QString(), "Tissue tables (*.json)");
      bool overwrite = false;
      if (!path.isEmpty() && this->Window->ConfirmOverwrite(path, overwrite) &&
        !this->Session()->SaveTissueTable(path.toStdString(), overwrite))
      {
        this->Window->Reporter()->Error(
          this, "Save tissue table", Q(this->Session()->GetLastError()));
      }
    });
  addButton("Import ITK-SNAP labels...", 2, 0,
    [this]()
    {
      QString path = QFileDialog::getOpenFileName(this, "Import ITK-SNAP label descriptions",
        QString(), "ITK-SNAP label files (*.txt);;All files (*)");
      if (!path.isEmpty() && !this->Session()->ImportITKSnapLabels(path.toStdString()))
      {
        this->Window->Reporter()->Error(
          this, "Import ITK-SNAP labels", Q(this->Session()->GetLastError()));
      }
    });
  addButton("Export ITK-SNAP labels...", 2, 1,
    [this]()
    {
      QString path = QFileDialog::getSaveFileName(
        this, "Export ITK-SNAP label descriptions", QString(), "ITK-SNAP label files (*.txt)");
      bool overwrite = false;
      if (!path.isEmpty() && this->Window->ConfirmOverwrite(path, overwrite) &&
        !this->Session()->ExportITKSnapLabels(path.toStdString(), overwrite))
      {
        this->Window->Reporter()->Error(
          this, "Export ITK-SNAP labels", Q(this->Session()->GetLastError()));
      }
    });
  this->Refresh();
}

void ChainMailTissuePanel::Refresh()
{
  this->Updating = true;
  vtkChainMailTissueTable* table = this->Session()->GetTissueTable();
  this->Rows->setRowCount(table->GetNumberOfTissues());
  for (int row = 0; row < table->GetNumberOfTissues(); ++row)
  {
    const auto& t = table->GetTissue(row);
    // Items are updated in place: Refresh may run inside the cellChanged of one of them.
    auto set = [&](int column, const QString& text, bool editable = true)
    {
      QTableWidgetItem* item = this->Rows->item(row, column);
      if (!item)
      {
        item = new QTableWidgetItem(text);
        this->Rows->setItem(row, column, item);
      }
      item->setText(text);
      item->setFlags(
        editable ? item->flags() | Qt::ItemIsEditable : item->flags() & ~Qt::ItemIsEditable);
      return item;
    };
    set(ColLabel, QString::number(t.Label), false);
    set(ColName, Q(t.Name));
    QTableWidgetItem* color = set(ColColor, "", false);
    color->setBackground(QColor::fromRgbF(t.Color[0], t.Color[1], t.Color[2]));
    color->setToolTip("Double-click to change");
    set(ColCompression, Triple(t.Compression));
    set(ColStretch, Triple(t.Stretch));
    set(ColShear, Triple(t.Shear));
    set(ColElasticCompression, Triple(t.ElasticCompression));
    set(ColElasticStretch, Triple(t.ElasticStretch));
    set(ColElasticShear, Triple(t.ElasticShear));
    set(ColRelaxation, QString::number(t.Relaxation));
    QTableWidgetItem* anchored = set(ColAnchored, "", false);
    anchored->setFlags(anchored->flags() | Qt::ItemIsUserCheckable);
    anchored->setCheckState(t.Anchored ? Qt::Checked : Qt::Unchecked);
    anchored->setToolTip("Pin every element of this tissue (bone attached to the body); "
                         "single elements: the pin tool");
  }
  this->Updating = false;
}

void ChainMailTissuePanel::CellEdited(int row, int column)
{
  // Updating: Refresh() writes the cells. Handling: the question's modal dialog takes the
  // focus from the cell's editor, which commits the same text again; one answer is enough.
  if (this->Updating || this->Handling)
  {
    return;
  }
  this->Handling = true;
  this->ApplyCell(row, column);
  this->Handling = false;
}

void ChainMailTissuePanel::ApplyCell(int row, int column)
{
  vtkChainMailTissueTable* table = this->Session()->GetTissueTable();
  const vtkChainMailTissueTable::Tissue* old =
    table->FindTissue(this->Rows->item(row, ColLabel)->text().toInt());
  if (!old)
  {
    return;
  }
  vtkChainMailTissueTable::Tissue t = *old;
  QString text = this->Rows->item(row, column)->text();
  bool ok = true;
  double* target = nullptr;
  switch (column)
  {
    case ColName:
      t.Name = text.toStdString();
      break;
    case ColCompression:
      target = t.Compression;
      break;
    case ColStretch:
      target = t.Stretch;
      break;
    case ColShear:
      target = t.Shear;
      break;
    case ColElasticCompression:
      target = t.ElasticCompression;
      break;
    case ColElasticStretch:
      target = t.ElasticStretch;
      break;
    case ColElasticShear:
      target = t.ElasticShear;
      break;
    case ColRelaxation:
      t.Relaxation = text.toDouble(&ok);
      break;
    case ColAnchored:
      t.Anchored = this->Rows->item(row, column)->checkState() == Qt::Checked;
      break;
    default:
      return;
  }
  if (target)
  {
    ok = ParseTriple(text, target);
  }
  std::string why;
  if (!ok)
  {
    why = "\"" + text.toStdString() + "\" is not a number or an i, j, k triple";
  }
  else if (!vtkChainMailTissueTable::Validate(t, why))
  {
    ok = false;
  }
  else if (!this->Session()->SetTissue(t))
  {
    why = this->Session()->GetLastError();
    ok = false;
    if (why.find("violat") != std::string::npos)
    {
      if (this->Window->Reporter()->Ask(this, "Tissue " + QString::number(t.Label),
            Q(why) + "\n\nReturn the object to rest and apply the change?", false))
      {
        ok = this->Session()->SetTissue(t, true);
        why = ok ? "" : this->Session()->GetLastError();
      }
      else
      {
        why.clear(); // declined: the answer was the user's, no error to report
      }
    }
  }
  if (!ok)
  {
    if (!why.empty())
    {
      this->Window->Reporter()->Error(this, "Tissue " + QString::number(t.Label), Q(why));
    }
    this->Refresh(); // the cell shows the table's value again
  }
}

void ChainMailTissuePanel::PickColor(int row)
{
  vtkChainMailTissueTable* table = this->Session()->GetTissueTable();
  const vtkChainMailTissueTable::Tissue* old =
    table->FindTissue(this->Rows->item(row, ColLabel)->text().toInt());
  if (!old)
  {
    return;
  }
  QColor color = QColorDialog::getColor(
    QColor::fromRgbF(old->Color[0], old->Color[1], old->Color[2]), this, "Tissue colour");
  if (!color.isValid())
  {
    return;
  }
  vtkChainMailTissueTable::Tissue t = *old;
  t.Color[0] = color.redF();
  t.Color[1] = color.greenF();
  t.Color[2] = color.blueF();
  if (!this->Session()->SetTissue(t))
  {
    this->Window->Reporter()->Error(this, "Tissue colour", Q(this->Session()->GetLastError()));
  }
}

//------------------------------------------------------------------------------
ChainMailBuildPanel::ChainMailBuildPanel(ChainMailMainWindow* window, QWidget* parent)
  : ChainMailPanel(window, parent)
{
  auto* layout = new QFormLayout(this);
  this->UseStride = new QRadioButton("Stride", this);
  this->UseTarget = new QRadioButton("At most (thousand elements)", this);
  this->Stride = new QSpinBox(this);
  this->Stride->setRange(1, 16);
  this->Target = new QSpinBox(this);
  this->Target->setRange(1, 100000);
  this->Target->setValue(1000);
  layout->addRow(this->UseStride, this->Stride);
  layout->addRow(this->UseTarget, this->Target);
  this->CropLabels = new QCheckBox("Crop to the labels' bounding box", this);
  this->UseCrop = new QCheckBox("Crop box (voxel indices, inclusive):", this);
  layout->addRow(this->CropLabels);
  layout->addRow(this->UseCrop);
  const char* names[3] = { "i", "j", "k" };
  for (int a = 0; a < 3; ++a)
  {
    auto* row = new QHBoxLayout();
    for (int e = 0; e < 2; ++e)
    {
      auto*& box = this->Crop[2 * a + e];
      box = new QSpinBox(this);
      box->setRange(0, 100000);
      row->addWidget(box);
    }
    layout->addRow(QString("%1 from / to:").arg(names[a]), row);
  }
  this->Info = new QLabel(this);
  this->Info->setWordWrap(true);
  layout->addRow(this->Info);
  auto* build = new QPushButton("Build the object", this);
  layout->addRow(build);
  connect(build, &QPushButton::clicked, this, [this]() { this->Window->BuildObject(); });
  this->Refresh();
}

void ChainMailBuildPanel::Refresh()
{
  const auto& b = this->Session()->GetBuildSettings();
  this->UseTarget->setChecked(b.TargetElementCount > 0);
  this->UseStride->setChecked(b.TargetElementCount <= 0);
  this->Stride->setValue(b.Stride[0]);
  if (b.TargetElementCount > 0)
  {
    this->Target->setValue(static_cast<int>(std::max<vtkIdType>(1, b.TargetElementCount / 1000)));
  }
  this->CropLabels->setChecked(b.CropToLabels);
  this->UseCrop->setChecked(b.UseCrop);
  vtkImageData* scan = this->Session()->GetScan();
  int d[3] = { 1, 1, 1 };
  if (scan)
  {
    scan->GetDimensions(d);
  }
  for (int c = 0; c < 6; ++c)
  {
    this->Crop[c]->setMaximum(std::max(d[c / 2] - 1, 0));
    this->Crop[c]->setValue(b.UseCrop ? b.Crop[c] : (c % 2 ? d[c / 2] - 1 : 0));
  }
  QString info;
  if (this->Session()->HasObject())
  {
    int g[3];
    this->Session()->GetDimensions(g);
    info = QString("Built: %1 elements, grid %2 x %3 x %4.")
             .arg(this->Session()->GetNumberOfElements())
             .arg(g[0])
             .arg(g[1])
             .arg(g[2]);
  }
  else
  {
    info = scan ? "No object yet: labels and a tissue per label are needed." : "No scan.";
  }
  this->Info->setText(info);
}

void ChainMailBuildPanel::Apply()
{
  vtkChainMailSession::BuildSettings b = this->Session()->GetBuildSettings();
  const int s = this->Stride->value();
  b.Stride[0] = b.Stride[1] = b.Stride[2] = s;
  b.TargetElementCount = this->UseTarget->isChecked() ? vtkIdType(this->Target->value()) * 1000 : 0;
  b.CropToLabels = this->CropLabels->isChecked();
  b.UseCrop = this->UseCrop->isChecked();
  for (int c = 0; c < 6; ++c)
  {
    b.Crop[c] = this->Crop[c]->value();
  }
  this->Session()->SetBuildSettings(b);
}

//------------------------------------------------------------------------------
ChainMailDeformPanel::ChainMailDeformPanel(ChainMailMainWindow* window, QWidget* parent)
  : ChainMailPanel(window, parent)
{
  auto* layout = new QVBoxLayout(this);
  auto* form = new QFormLayout();
  layout->addLayout(form);
  this->Mode = new QComboBox(this);
  for (int m = vtkChainMailGeometryFilter::Points; m <= vtkChainMailGeometryFilter::Cells2D; ++m)
  {
    this->Mode->addItem(vtkChainMailGeometryFilter::GetModeAsString(m), m);
  }
  this->Mode->setCurrentIndex(this->Mode->findData(vtkChainMailGeometryFilter::Surface));
  form->addRow("Render mode:", this->Mode);
  this->Colors = new QComboBox(this);
  this->Colors->addItem("Tissue", vtkChainMailRenderHelper::Tissue);
  this->Colors->addItem("Intensity", vtkChainMailRenderHelper::ElementColor);
  this->Colors->addItem("Displacement", vtkChainMailRenderHelper::DisplacementMagnitude);
  this->Colors->addItem("Solid", vtkChainMailRenderHelper::Solid);
  form->addRow("Colour by:", this->Colors);
  connect(this->Mode, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
    [this](int)
    {
      this->Window->ObjectView()->SetRenderMode(this->Mode->currentData().toInt());
      this->Window->ScheduleRender();
    });
  connect(this->Colors, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
    [this](int)
    {
      this->Window->ObjectView()->SetColorMode(this->Colors->currentData().toInt());
      this->Window->ScheduleRender();
    });

  auto* relax = new QGroupBox("Relaxation (idle time)", this);
  auto* relaxLayout = new QHBoxLayout(relax);
  this->Play = new QPushButton("Play", relax);
  this->Play->setCheckable(true);
  this->Rate = new QSpinBox(relax);
  this->Rate->setRange(1, 200);
  this->Rate->setValue(this->Session()->GetRelaxationSweepsPerStep());
  this->Rate->setSuffix(" sweeps/step");
  relaxLayout->addWidget(this->Play);
  relaxLayout->addWidget(this->Rate);
  layout->addWidget(relax);
  connect(this->Play, &QPushButton::toggled, this,
    [this](bool on)
    {
      if (!this->Updating)
      {
        this->Session()->SetRelaxationPlaying(on);
        this->Play->setText(on ? "Pause" : "Play");
      }
    });
  connect(this->Rate, QOverload<int>::of(&QSpinBox::valueChanged), this,
    [this](int v) { this->Session()->SetRelaxationSweepsPerStep(v); });

  auto* obstacles = new QGroupBox("Obstacles", this);
  auto* ob = new QVBoxLayout(obstacles);
  this->Obstacles = new QListWidget(obstacles);
  this->Obstacles->setMaximumHeight(80);
  ob->addWidget(this->Obstacles);
  auto* obButtons = new QHBoxLayout();
  auto* addSphere = new QPushButton("Add sphere", obstacles);
  auto* addPlane = new QPushButton("Add plane", obstacles);
  auto* remove = new QPushButton("Remove", obstacles);
  obButtons->addWidget(addSphere);
  obButtons->addWidget(addPlane);
  obButtons->addWidget(remove);
  ob->addLayout(obButtons);
  auto* obForm = new QFormLayout();
  ob->addLayout(obForm);
  auto* centerRow = new QHBoxLayout();
  auto* normalRow = new QHBoxLayout();
  for (int c = 0; c < 3; ++c)
  {
    this->Center[c] = NumberBox(-1e5, 1e5, 0, 1, obstacles);
    this->Normal[c] = NumberBox(-1, 1, c == 2 ? 1 : 0, 2, obstacles);
    this->Normal[c]->setSingleStep(0.1);
    centerRow->addWidget(this->Center[c]);
    normalRow->addWidget(this->Normal[c]);
  }
  this->Radius = NumberBox(0.01, 1e5, 10, 1, obstacles);
  obForm->addRow("Centre:", centerRow);
  obForm->addRow("Radius:", this->Radius);
  obForm->addRow("Normal:", normalRow);
  layout->addWidget(obstacles);
  connect(addSphere, &QPushButton::clicked, this, [this]() { this->AddSphere(); });
  connect(addPlane, &QPushButton::clicked, this, [this]() { this->AddPlane(); });
  connect(remove, &QPushButton::clicked, this,
    [this]()
    {
      int row = this->Obstacles->currentRow();
      if (row >= 0 && !this->Session()->RemoveObstacle(row))
      {
        this->Window->Reporter()->Error(
          this, "Remove obstacle", Q(this->Session()->GetLastError()));
      }
    });
  connect(this->Obstacles, &QListWidget::currentRowChanged, this,
    [this](int) { this->ObstacleSelected(); });
  for (int c = 0; c < 3; ++c)
  {
    connect(this->Center[c], QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
      [this](double) { this->ObstacleEdited(); });
    connect(this->Normal[c], QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
      [this](double) { this->ObstacleEdited(); });
  }
  connect(this->Radius, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
    [this](double) { this->ObstacleEdited(); });

  auto* pins = new QHBoxLayout();
  this->PinsText = new QLabel(this);
  auto* clearPins = new QPushButton("Free all pins", this);
  clearPins->setToolTip("Free the pin tool's pins; anchored tissues stay pinned (Tissues panel)");
  pins->addWidget(this->PinsText, 1);
  pins->addWidget(clearPins);
  layout->addLayout(pins);
  connect(clearPins, &QPushButton::clicked, this, [this]() { this->Session()->ClearPins(); });
  this->ScalpelButton = new QPushButton("Scalpel", this);
  this->ScalpelButton->setCheckable(true);
  this->ScalpelButton->setToolTip("While on, a left-button drag over the object cuts it along "
                                  "the stroke, through its whole depth (one undo step per cut)");
  layout->addWidget(this->ScalpelButton);
  auto* reset = new QPushButton("Reset to rest", this);
  layout->addWidget(reset);
  connect(reset, &QPushButton::clicked, this, [this]() { this->Session()->ResetToRest(); });
  static const char* dragHint = "Drag the object in the 3D view; P pins or frees the element "
                                "under the cursor; Shift keeps a drag to one axis.";
  static const char* scalpelHint =
    "Scalpel on: a left-button stroke across the object in the 3D view cuts it through its "
    "whole depth (Ctrl+Z heals the cut); the camera stays. Turn it off to drag again.";
  this->HintText = new QLabel(dragHint, this);
  this->HintText->setWordWrap(true);
  layout->addWidget(this->HintText);
  connect(this->ScalpelButton, &QPushButton::toggled, this,
    [this](bool on)
    {
      this->Window->ObjectView()->SetScalpel(on);
      this->HintText->setText(on ? scalpelHint : dragHint);
    });
  layout->addStretch(1);
  this->Refresh();
}

void ChainMailDeformPanel::Refresh()
{
  this->Updating = true;
  vtkChainMailSession* s = this->Session();
  this->Play->setChecked(s->GetRelaxationPlaying());
  this->Play->setText(s->GetRelaxationPlaying() ? "Pause" : "Play");
  int current = this->Obstacles->currentRow();
  this->Obstacles->clear();
  for (int n = 0; n < s->GetNumberOfObstacles(); ++n)
  {
    const auto& o = s->GetObstacle(n);
    this->Obstacles->addItem(o.Type == vtkChainMailSession::SPHERE
        ? QString("sphere at %1, %2, %3 r %4")
            .arg(o.Center[0])
            .arg(o.Center[1])
            .arg(o.Center[2])
            .arg(o.Radius)
        : QString("plane at %1, %2, %3").arg(o.Center[0]).arg(o.Center[1]).arg(o.Center[2]));
  }
  if (current >= 0 && current < this->Obstacles->count())
  {
    this->Obstacles->setCurrentRow(current);
  }
  else if (this->Obstacles->count() > 0)
  {
    this->Obstacles->setCurrentRow(this->Obstacles->count() - 1);
  }
  // Anchored tissues pin too (issue 14): say how many, so that "Free all pins" (the tool's
  // pins only) does not read as freeing them.
  const vtkIdType tool = s->HasObject() ? s->GetNumberOfPinned() : 0;
  const vtkIdType all = s->HasObject() ? s->GetFilter()->GetNumberOfPinned() : 0;
  this->PinsText->setText(all > tool
      ? QString("%1 pinned (%2 by the pin tool, the rest by anchored tissues)").arg(all).arg(tool)
      : QString("%1 pinned").arg(tool));
  this->Updating = false;
  this->ObstacleSelected();
}

bool ChainMailDeformPanel::AddSphere()
{
  vtkChainMailSession* s = this->Session();
  if (!s->HasObject())
  {
    return false;
  }
  double b[6];
  s->GetDeformedGrid()->GetBounds(b);
  double size = std::max({ b[1] - b[0], b[3] - b[2], b[5] - b[4] });
  vtkChainMailSession::Obstacle o;
  o.Type = vtkChainMailSession::SPHERE;
  o.Radius = 0.15 * size;
  o.Center[0] = 0.5 * (b[0] + b[1]);
  o.Center[1] = 0.5 * (b[2] + b[3]);
  o.Center[2] = b[5] + 1.1 * o.Radius; // just above the object
  if (s->AddObstacle(o) < 0)
  {
    this->Window->Reporter()->Error(this, "Add sphere", Q(s->GetLastError()));
    return false;
  }
  return true;
}

bool ChainMailDeformPanel::AddPlane()
{
  vtkChainMailSession* s = this->Session();
  if (!s->HasObject())
  {
    return false;
  }
  double b[6];
  s->GetDeformedGrid()->GetBounds(b);
  vtkChainMailSession::Obstacle o;
  o.Type = vtkChainMailSession::PLANE;
  o.Center[0] = 0.5 * (b[0] + b[1]);
  o.Center[1] = 0.5 * (b[2] + b[3]);
  o.Center[2] = b[4] - 0.02 * (b[5] - b[4]); // a floor under the object
  o.Normal[0] = 0;
  o.Normal[1] = 0;
  o.Normal[2] = 1;
  if (s->AddObstacle(o) < 0)
  {
    this->Window->Reporter()->Error(this, "Add plane", Q(s->GetLastError()));
    return false;
  }
  return true;
}

void ChainMailDeformPanel::ObstacleSelected()
{
  int row = this->Obstacles->currentRow();
  vtkChainMailSession* s = this->Session();
  if (row < 0 || row >= s->GetNumberOfObstacles())
  {
    return;
  }
  bool was = this->Updating;
  this->Updating = true;
  const auto& o = s->GetObstacle(row);
  for (int c = 0; c < 3; ++c)
  {
    this->Center[c]->setValue(o.Center[c]);
    this->Normal[c]->setValue(o.Normal[c]);
  }
  this->Radius->setValue(o.Radius);
  this->Radius->setEnabled(o.Type == vtkChainMailSession::SPHERE);
  for (auto* n : this->Normal)
  {
    n->setEnabled(o.Type == vtkChainMailSession::PLANE);
  }
  this->Updating = was;
}

void ChainMailDeformPanel::ObstacleEdited()
{
  int row = this->Obstacles->currentRow();
  vtkChainMailSession* s = this->Session();
  if (this->Updating || row < 0 || row >= s->GetNumberOfObstacles())
  {
    return;
  }
  vtkChainMailSession::Obstacle o = s->GetObstacle(row);
  double length = 0.0;
  for (int c = 0; c < 3; ++c)
  {
    o.Center[c] = this->Center[c]->value();
    o.Normal[c] = this->Normal[c]->value();
    length += o.Normal[c] * o.Normal[c];
  }
  if (o.Type == vtkChainMailSession::PLANE)
  {
    if (length <= 0.0)
    {
      return;
    }
    for (double& n : o.Normal)
    {
      n /= std::sqrt(length);
    }
  }
  o.Radius = this->Radius->value();
  if (!s->SetObstacle(row, o))
  {
    this->Window->Reporter()->Error(this, "Move obstacle", Q(s->GetLastError()));
    this->Refresh();
  }
}
