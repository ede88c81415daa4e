#include "vtkChainMailScanSegmentation.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"

#include "itkConfidenceConnectedImageFilter.h"
#include "itkConnectedThresholdImageFilter.h"
#include "itkDiscreteGaussianImageFilter.h"
#include "itkImage.h"
#include "itkOtsuMultipleThresholdsImageFilter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

vtkStandardNewMacro(vtkChainMailScanSegmentation);

namespace
{
using FloatImage = itk::Image<float, 3>;
using LabelImage = itk::Image<unsigned short, 3>;

template <typename TImage>
typename TImage::Pointer MakeImage(vtkImageData* like)
{
  auto image = TImage::New();
  int dims[3];
  like->GetDimensions(dims);
  typename TImage::RegionType region;
  typename TImage::SpacingType spacing;
  typename TImage::PointType origin;
  typename TImage::DirectionType direction;
  const double* d = like->GetDirectionMatrix()->GetData();
  for (int a = 0; a < 3; ++a)
  {
    region.SetSize(a, dims[a]);
    spacing[a] = like->GetSpacing()[a];
    origin[a] = like->GetOrigin()[a];
    for (int b = 0; b < 3; ++b)
    {
      direction[a][b] = d[3 * a + b];
    }
  }
  image->SetRegions(region);
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  return image;
}

// The labels an ITK filter wrote into `grown`, into our buffer.
void CopyRegion(const LabelImage* grown, unsigned short* labels, vtkIdType n)
{
  const unsigned short* g = grown->GetBufferPointer();
  std::copy(g, g + n, labels);
}

// 6-neighbours of voxel p of an nx x ny x nz image.
struct Neighbours
{
  vtkIdType Dims[3];
  template <typename Visit>
  void operator()(vtkIdType p, Visit&& visit) const
  {
    const vtkIdType nx = this->Dims[0], nxy = this->Dims[0] * this->Dims[1];
    const vtkIdType idx[3] = { p % nx, (p / nx) % this->Dims[1], p / nxy };
    const vtkIdType step[3] = { 1, nx, nxy };
    for (int a = 0; a < 3; ++a)
    {
      if (idx[a] > 0)
      {
        visit(p - step[a]);
      }
      if (idx[a] + 1 < this->Dims[a])
      {
        visit(p + step[a]);
      }
    }
  }
};

Neighbours NeighboursOf(const LabelImage* image)
{
  const auto size = image->GetLargestPossibleRegion().GetSize();
  return Neighbours{ { static_cast<vtkIdType>(size[0]), static_cast<vtkIdType>(size[1]),
    static_cast<vtkIdType>(size[2]) } };
}

// Enclosed background (not 6-connected to the image's border) takes the label of the nearest
// labelled voxel, breadth first from the hole's rim, one layer at a time.
void FillHoles(LabelImage* labelImage, vtkIdType n)
{
  unsigned short* labels = labelImage->GetBufferPointer();
  const Neighbours neighbours = NeighboursOf(labelImage);
  const vtkIdType* d = neighbours.Dims;
  // Background reachable from the border.
  std::vector<unsigned char> outside(n, 0);
  std::vector<vtkIdType> queue;
  for (vtkIdType p = 0; p < n; ++p)
  {
    const vtkIdType i = p % d[0], j = (p / d[0]) % d[1], k = p / (d[0] * d[1]);
    const bool border =
      i == 0 || j == 0 || k == 0 || i == d[0] - 1 || j == d[1] - 1 || k == d[2] - 1;
    if (border && !labels[p])
    {
      outside[p] = 1;
      queue.push_back(p);
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q)
  {
    neighbours(queue[q],
      [&](vtkIdType r)
      {
        if (!labels[r] && !outside[r])
        {
          outside[r] = 1;
          queue.push_back(r);
        }
      });
  }
  // Layers of hole voxels, each taking the first labelled neighbour of the previous layers.
  std::vector<vtkIdType> front, next;
  for (vtkIdType p = 0; p < n; ++p)
  {
    if (!labels[p] && !outside[p])
    {
      bool rim = false;
      neighbours(p, [&](vtkIdType r) { rim = rim || labels[r] != 0; });
      if (rim)
      {
        front.push_back(p);
      }
    }
  }
  std::vector<unsigned short> assigned;
  while (!front.empty())
  {
    assigned.assign(front.size(), 0);
    for (std::size_t f = 0; f < front.size(); ++f)
    {
      neighbours(front[f],
        [&](vtkIdType r)
        {
          if (!assigned[f] && labels[r])
          {
            assigned[f] = labels[r];
          }
        });
    }
    for (std::size_t f = 0; f < front.size(); ++f)
    {
      labels[front[f]] = assigned[f];
    }
    next.clear();
    for (vtkIdType p : front)
    {
      neighbours(p,
        [&](vtkIdType r)
        {
          if (!labels[r] && !outside[r])
          {
            next.push_back(r);
          }
        });
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    front.swap(next);
  }
}

// Keep the largest 6-connected part of the object (label != 0); the first found wins ties.
void KeepLargest(LabelImage* labelImage, vtkIdType n)
{
  unsigned short* labels = labelImage->GetBufferPointer();
  const Neighbours neighbours = NeighboursOf(labelImage);
  std::vector<unsigned int> component(n, 0);
  std::vector<vtkIdType> queue;
  unsigned int count = 0, best = 0;
  std::size_t bestSize = 0;
  for (vtkIdType p = 0; p < n; ++p)
  {
    if (!labels[p] || component[p])
    {
      continue;
    }
    ++count;
    queue.assign(1, p);
    component[p] = count;
    for (std::size_t q = 0; q < queue.size(); ++q)
    {
      neighbours(queue[q],
        [&](vtkIdType r)
        {
          if (labels[r] && !component[r])
          {
            component[r] = count;
            queue.push_back(r);
          }
        });
    }
    if (queue.size() > bestSize)
    {
      bestSize = queue.size();
      best = count;
    }
  }
  for (vtkIdType p = 0; p < n; ++p)
  {
    if (component[p] != best)
    {
      labels[p] = 0;
    }
  }
}

// The scan as a float image, smoothed when sigma > 0.
FloatImage::Pointer IntensityImage(vtkImageData* input, vtkDataArray* scalars, double sigma)
{
  const vtkIdType n = input->GetNumberOfPoints();
  FloatImage::Pointer intensity = MakeImage<FloatImage>(input);
  float* f = intensity->GetBufferPointer();
  vtkSMPTools::For(0, n,
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType p = begin; p < end; ++p)
      {
        f[p] = static_cast<float>(scalars->GetComponent(p, 0));
      }
    });
  if (sigma > 0)
  {
    auto smooth = itk::DiscreteGaussianImageFilter<FloatImage, FloatImage>::New();
    smooth->SetInput(intensity);
    smooth->SetVariance(sigma * sigma);
    smooth->SetUseImageSpacing(true);
    smooth->SetMaximumKernelWidth(64);
    smooth->Update();
    intensity = smooth->GetOutput();
  }
  return intensity;
}

// The region grown from one seed (ConnectedThreshold, or ConfidenceConnected with `confidence`).
struct Growth
{
  int Seed[3];
  double Lower, Upper; // ConnectedThreshold
  double Multiplier;   // ConfidenceConnected
  int Iterations;
  unsigned short Label;
};

void GrowRegion(
  FloatImage* intensity, bool confidence, const Growth& g, unsigned short* labels, vtkIdType n)
{
  LabelImage::IndexType seed;
  for (int a = 0; a < 3; ++a)
  {
    seed[a] = g.Seed[a];
  }
  if (!confidence)
  {
    auto grow = itk::ConnectedThresholdImageFilter<FloatImage, LabelImage>::New();
    grow->SetInput(intensity);
    grow->SetLower(static_cast<float>(g.Lower));
    grow->SetUpper(static_cast<float>(g.Upper));
    grow->SetReplaceValue(g.Label);
    grow->AddSeed(seed);
    grow->Update();
    CopyRegion(grow->GetOutput(), labels, n);
  }
  else
  {
    auto grow = itk::ConfidenceConnectedImageFilter<FloatImage, LabelImage>::New();
    grow->SetInput(intensity);
    grow->SetMultiplier(g.Multiplier);
    grow->SetNumberOfIterations(g.Iterations);
    grow->SetInitialNeighborhoodRadius(1);
    grow->SetReplaceValue(g.Label);
    grow->AddSeed(seed);
    grow->Update();
    CopyRegion(grow->GetOutput(), labels, n);
  }
}

void OtsuClasses(
  FloatImage* intensity, int thresholds, int bins, unsigned short* labels, vtkIdType n)
{
  auto otsu = itk::OtsuMultipleThresholdsImageFilter<FloatImage, LabelImage>::New();
  otsu->SetInput(intensity);
  otsu->SetNumberOfThresholds(thresholds);
  otsu->SetNumberOfHistogramBins(bins);
  otsu->SetLabelOffset(0);
  otsu->Update();
  CopyRegion(otsu->GetOutput(), labels, n);
}

// The labels in the type RequestInformation announced: unsigned short when some label can
// exceed 255, else unsigned char.
vtkSmartPointer<vtkDataArray> LabelArray(const unsigned short* labels, vtkIdType n, bool wide)
{
  vtkSmartPointer<vtkDataArray> out;
  if (wide)
  {
    auto array = vtkSmartPointer<vtkUnsignedShortArray>::New();
    array->SetNumberOfTuples(n);
    std::copy(labels, labels + n, array->GetPointer(0));
    out = array;
  }
  else
  {
    auto array = vtkSmartPointer<vtkUnsignedCharArray>::New();
    array->SetNumberOfTuples(n);
    unsigned char* o = array->GetPointer(0);
    for (vtkIdType p = 0; p < n; ++p)
    {
      o[p] = static_cast<unsigned char>(labels[p]);
    }
    out = array;
  }
  out->SetName("Label");
  return out;
}
}

//------------------------------------------------------------------------------
vtkChainMailScanSegmentation::vtkChainMailScanSegmentation() = default;

void vtkChainMailScanSegmentation::AddThreshold(double lo, double hi, int label)
{
  if (!(lo < hi) || label < 1 || label > 65535)
  {
    vtkErrorMacro(<< "Bad threshold rule " << lo << "," << hi << "," << label
                  << ": need lo < hi and a label in 1..65535.");
    return;
  }
  this->Rules.push_back(Rule{ lo, hi, label });
  this->Modified();
}

void vtkChainMailScanSegmentation::RemoveAllThresholds()
{
  if (!this->Rules.empty())
  {
    this->Rules.clear();
    this->Modified();
  }
}

//------------------------------------------------------------------------------
int vtkChainMailScanSegmentation::LargestLabel() const
{
  int maxLabel = 0;
  switch (this->Method)
  {
    case THRESHOLDS:
      for (const Rule& r : this->Rules)
      {
        maxLabel = std::max(maxLabel, r.Label);
      }
      break;
    case CT_PRESET:
      maxLabel = 3;
      break;
    case OTSU:
      maxLabel = this->NumberOfOtsuThresholds;
      break;
    default:
      maxLabel = this->SeedLabel;
  }
  return maxLabel;
}

int vtkChainMailScanSegmentation::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkDataObject::SetPointDataActiveScalarInfo(outputVector->GetInformationObject(0),
    this->LargestLabel() > 255 ? VTK_UNSIGNED_SHORT : VTK_UNSIGNED_CHAR, 1);
  return 1;
}

std::string vtkChainMailScanSegmentation::CheckInput(vtkImageData* input) const
{
  vtkDataArray* scalars = input ? input->GetPointData()->GetScalars() : nullptr;
  if (!scalars || input->GetNumberOfPoints() == 0)
  {
    return "The input image has no scalars.";
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    return "The input image has " + std::to_string(scalars->GetNumberOfComponents()) +
      " components per voxel; segmentation needs one.";
  }
  if (this->Method == THRESHOLDS && this->Rules.empty())
  {
    return "No threshold rules: add at least one (AddThreshold).";
  }
  int dims[3];
  input->GetDimensions(dims);
  const bool growing = this->Method == CONNECTED_THRESHOLD || this->Method == CONFIDENCE_CONNECTED;
  for (int a = 0; a < 3 && growing; ++a)
  {
    if (this->Seed[a] < 0 || this->Seed[a] >= dims[a])
    {
      return "Seed (" + std::to_string(this->Seed[0]) + "," + std::to_string(this->Seed[1]) + "," +
        std::to_string(this->Seed[2]) + ") is outside the image of " + std::to_string(dims[0]) +
        "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]) + " voxels.";
    }
  }
  // Thresholds without smoothing compare the voxels themselves, in double: exact for every
  // voxel type up to 2^53. The other methods run in float, which holds integers exactly only
  // up to 2^24: a scan beyond that would be segmented wrongly without a word.
  double range[2];
  scalars->GetRange(range, 0);
  const double largest = std::max(std::fabs(range[0]), std::fabs(range[1]));
  const int type = scalars->GetDataType();
  const bool wide = type != VTK_FLOAT && type != VTK_CHAR && type != VTK_SIGNED_CHAR &&
    type != VTK_UNSIGNED_CHAR && type != VTK_SHORT && type != VTK_UNSIGNED_SHORT;
  if (wide && !this->ExactThresholds() && largest > 16777216.0)
  {
    char text[64];
    std::snprintf(text, sizeof(text), "%.17g", largest);
    return std::string("The scan's ") + scalars->GetDataTypeAsString() + " voxels reach " + text +
      ", beyond the 2^24 that this method's float arithmetic holds exactly; use --threshold "
      "without --smooth, or rescale the scan.";
  }
  if (this->ExactThresholds() && largest > 9007199254740992.0)
  {
    return "The scan's voxels exceed 2^53, which thresholds cannot compare exactly.";
  }
  return std::string();
}

bool vtkChainMailScanSegmentation::ExactThresholds() const
{
  return (this->Method == THRESHOLDS || this->Method == CT_PRESET) && !(this->SmoothingSigma > 0);
}

void vtkChainMailScanSegmentation::Threshold(
  vtkDataArray* scalars, const float* f, unsigned short* labels, vtkIdType n) const
{
  std::vector<Rule> rules = this->Rules;
  if (this->Method == CT_PRESET)
  {
    const double inf = std::numeric_limits<double>::infinity();
    rules = { { -400, -30, 1 }, { -30, 300, 2 }, { 300, inf, 3 } };
  }
  const bool exact = this->ExactThresholds();
  vtkSMPTools::For(0, n,
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType p = begin; p < end; ++p)
      {
        unsigned short label = 0;
        const double v = exact ? scalars->GetComponent(p, 0) : f[p];
        for (const Rule& r : rules)
        {
          if (v >= r.Lo && v < r.Hi)
          {
            label = static_cast<unsigned short>(r.Label);
          }
        }
        labels[p] = label;
      }
    });
}

int vtkChainMailScanSegmentation::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* input = vtkImageData::GetData(inputVector[0]);
  vtkImageData* output = vtkImageData::GetData(outputVector);
  output->Initialize();
  this->LastError = this->CheckInput(input);
  if (!this->LastError.empty())
  {
    vtkErrorMacro(<< this->LastError);
    return 1;
  }
  vtkDataArray* scalars = input->GetPointData()->GetScalars();
  const vtkIdType n = input->GetNumberOfPoints();
  try
  {
    FloatImage::Pointer intensity = IntensityImage(input, scalars, this->SmoothingSigma);
    LabelImage::Pointer labelImage = MakeImage<LabelImage>(input);
    unsigned short* labels = labelImage->GetBufferPointer();
    switch (this->Method)
    {
      case THRESHOLDS:
      case CT_PRESET:
        this->Threshold(scalars, intensity->GetBufferPointer(), labels, n);
        break;
      case OTSU:
        OtsuClasses(
          intensity, this->NumberOfOtsuThresholds, this->NumberOfHistogramBins, labels, n);
        break;
      default:
      {
        const Growth g{ { this->Seed[0], this->Seed[1], this->Seed[2] }, this->SeedLower,
          this->SeedUpper, this->ConfidenceMultiplier, this->ConfidenceIterations,
          static_cast<unsigned short>(this->SeedLabel) };
        GrowRegion(intensity, this->Method == CONFIDENCE_CONNECTED, g, labels, n);
      }
    }
    intensity = nullptr;
    if (this->FillHoles)
    {
      ::FillHoles(labelImage, n);
    }
    if (this->KeepLargestComponent)
    {
      KeepLargest(labelImage, n);
    }
    output->CopyStructure(input);
    output->GetPointData()->SetScalars(LabelArray(labels, n, this->LargestLabel() > 255));
  }
  catch (const itk::ExceptionObject& e)
  {
    output->Initialize();
    this->LastError = std::string("ITK failed: ") + e.GetDescription();
    vtkErrorMacro(<< this->LastError);
  }
  catch (const std::bad_alloc&)
  {
    output->Initialize();
    this->LastError = "The segmentation does not fit in memory.";
    vtkErrorMacro(<< this->LastError);
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkChainMailScanSegmentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Method: " << this->Method << "\n";
  os << indent << "Thresholds: " << this->Rules.size() << "\n";
  for (const Rule& r : this->Rules)
  {
    os << indent.GetNextIndent() << r.Lo << " <= v < " << r.Hi << " -> " << r.Label << "\n";
  }
  os << indent << "NumberOfOtsuThresholds: " << this->NumberOfOtsuThresholds << "\n";
  os << indent << "NumberOfHistogramBins: " << this->NumberOfHistogramBins << "\n";
  os << indent << "Seed: " << this->Seed[0] << " " << this->Seed[1] << " " << this->Seed[2] << "\n";
  os << indent << "SeedLower: " << this->SeedLower << "\n";
  os << indent << "SeedUpper: " << this->SeedUpper << "\n";
  os << indent << "SeedLabel: " << this->SeedLabel << "\n";
  os << indent << "ConfidenceMultiplier: " << this->ConfidenceMultiplier << "\n";
  os << indent << "ConfidenceIterations: " << this->ConfidenceIterations << "\n";
  os << indent << "SmoothingSigma: " << this->SmoothingSigma << "\n";
  os << indent << "FillHoles: " << this->FillHoles << "\n";
  os << indent << "KeepLargestComponent: " << this->KeepLargestComponent << "\n";
}
