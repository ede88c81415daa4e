#include "ChainMailScanPhantom.h"

#include "vtkChainMailScanReader.h"
#include "vtkChainMailScanWriter.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkShortArray.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace chainmail_test
{
namespace
{
void SetGeometry(vtkImageData* image, const PhantomGeometry& g)
{
  image->SetDimensions(g.Dims);
  image->SetSpacing(g.Spacing);
  image->SetOrigin(g.Origin);
  image->SetDirectionMatrix(g.Direction);
}
}

vtkSmartPointer<vtkImageData> MakeCTPhantom(const PhantomGeometry& g)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  SetGeometry(image, g);
  vtkNew<vtkShortArray> hu;
  hu->SetName("Scalars");
  hu->SetNumberOfTuples(static_cast<vtkIdType>(g.Dims[0]) * g.Dims[1] * g.Dims[2]);
  vtkIdType id = 0;
  for (int k = 0; k < g.Dims[2]; ++k)
  {
    for (int j = 0; j < g.Dims[1]; ++j)
    {
      for (int i = 0; i < g.Dims[0]; ++i)
      {
        // Normalised coordinates in [-1, 1] over the middle of the image.
        const double x = (i - 0.5 * (g.Dims[0] - 1)) / (0.42 * g.Dims[0]);
        const double y = (j - 0.5 * (g.Dims[1] - 1)) / (0.42 * g.Dims[1]);
        const double z = (k - 0.5 * (g.Dims[2] - 1)) / (0.45 * g.Dims[2]);
        const double r = std::sqrt(x * x + y * y + z * z);
        short v = AirHU;
        if (r <= 1.0)
        {
          v = r > 0.85 ? FatHU : SoftHU;
          if (x * x + y * y < 0.06 && std::abs(z) < 0.8)
          {
            v = BoneHU;
          }
        }
        hu->SetValue(id++, v);
      }
    }
  }
  image->GetPointData()->SetScalars(hu);
  return image;
}

vtkSmartPointer<vtkImageData> PhantomLabels(vtkImageData* ct)
{
  auto labels = vtkSmartPointer<vtkImageData>::New();
  labels->CopyStructure(ct);
  vtkDataArray* hu = ct->GetPointData()->GetScalars();
  vtkNew<vtkUnsignedCharArray> l;
  l->SetName("Label");
  l->SetNumberOfTuples(hu->GetNumberOfTuples());
  for (vtkIdType p = 0; p < hu->GetNumberOfTuples(); ++p)
  {
    const double v = hu->GetComponent(p, 0);
    l->SetValue(p, v < -400 ? 0 : v < -30 ? 1 : v < 300 ? 2 : 3);
  }
  labels->GetPointData()->SetScalars(l);
  return labels;
}

vtkSmartPointer<vtkImageData> MakeRamp(int type, const PhantomGeometry& g)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  SetGeometry(image, g);
  vtkSmartPointer<vtkDataArray> values =
    vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(type));
  values->SetName("Scalars");
  values->SetNumberOfTuples(static_cast<vtkIdType>(g.Dims[0]) * g.Dims[1] * g.Dims[2]);
  vtkIdType id = 0;
  const bool isUnsigned = type == VTK_UNSIGNED_CHAR || type == VTK_UNSIGNED_SHORT ||
    type == VTK_UNSIGNED_INT || type == VTK_UNSIGNED_LONG || type == VTK_UNSIGNED_LONG_LONG;
  for (int k = 0; k < g.Dims[2]; ++k)
  {
    for (int j = 0; j < g.Dims[1]; ++j)
    {
      for (int i = 0; i < g.Dims[0]; ++i)
      {
        double v = i + 2 * j + 3 * k - (isUnsigned ? 0 : 7);
        if (type == VTK_FLOAT || type == VTK_DOUBLE)
        {
          v += 0.25;
        }
        if (type == VTK_UNSIGNED_CHAR || type == VTK_SIGNED_CHAR)
        {
          v = std::fmod(v, 100.0);
        }
        values->SetComponent(id++, 0, v);
      }
    }
  }
  image->GetPointData()->SetScalars(values);
  return image;
}

void WriteScan(vtkImageData* image, const std::string& path, const std::string& prefix,
  const std::string& description)
{
  vtkNew<vtkChainMailScanWriter> writer;
  writer->SetInputData(image);
  const bool dicom = path.size() > 4 && path.compare(path.size() - 4, 4, ".dcm") == 0;
  writer->SetFileName(path.c_str());
  writer->SetDICOMSeries(dicom);
  writer->SetFilePrefix(prefix.c_str());
  writer->SetSeriesDescription(description.c_str());
  writer->Write();
  ASSERT_EQ(writer->GetLastError(), "") << path;
}

vtkSmartPointer<vtkImageData> ReadScan(
  const std::string& path, std::string* error, int seriesIndex, const std::string& seriesUID)
{
  vtkNew<vtkChainMailScanReader> reader;
  reader->SetFileName(path.c_str());
  reader->SetSeriesIndex(seriesIndex);
  if (!seriesUID.empty())
  {
    reader->SetSeriesIdentifier(seriesUID.c_str());
  }
  reader->Update();
  if (error)
  {
    *error = reader->GetLastError();
  }
  if (!reader->GetLastError().empty())
  {
    EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 0) << "a failed read leaves no output";
    return nullptr;
  }
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->ShallowCopy(reader->GetOutput());
  return image;
}

std::string TempDirectory(const std::string& name)
{
  const fs::path dir =
    fs::temp_directory_path() / ("chainmail-scan-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void WriteText(const std::string& path, const std::string& text)
{
  std::ofstream out(path, std::ios::binary);
  out << text;
}

void Truncate(const std::string& path, long size)
{
  fs::resize_file(path, static_cast<std::uintmax_t>(size));
}

long FileSize(const std::string& path)
{
  return static_cast<long>(fs::file_size(path));
}
}
