// Scan IO: every format round-trips geometry, voxel type and values; every kind of bad file
// gets a clear error and an empty output.
#include "ChainMailScanPhantom.h"

#include "vtkChainMailScanReader.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkPointData.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

using namespace chainmail_test;
namespace fs = std::filesystem;

namespace
{
// Rotated (det +1), so that every format must store a real direction.
PhantomGeometry Rotated()
{
  PhantomGeometry g;
  const double d[9] = { 0, -1, 0, 1, 0, 0, 0, 0, 1 };
  std::copy(d, d + 9, g.Direction);
  return g;
}

void ExpectSameImage(vtkImageData* expected, vtkImageData* actual, double tolerance)
{
  ASSERT_NE(actual, nullptr);
  int de[3], da[3];
  expected->GetDimensions(de);
  actual->GetDimensions(da);
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_EQ(de[a], da[a]);
    EXPECT_NEAR(expected->GetSpacing()[a], actual->GetSpacing()[a], tolerance);
    EXPECT_NEAR(expected->GetOrigin()[a], actual->GetOrigin()[a], tolerance);
  }
  for (int c = 0; c < 9; ++c)
  {
    EXPECT_NEAR(expected->GetDirectionMatrix()->GetData()[c],
      actual->GetDirectionMatrix()->GetData()[c], tolerance);
  }
  vtkDataArray* e = expected->GetPointData()->GetScalars();
  vtkDataArray* a = actual->GetPointData()->GetScalars();
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->GetDataType(), e->GetDataType());
  ASSERT_EQ(a->GetNumberOfTuples(), e->GetNumberOfTuples());
  vtkIdType mismatches = 0;
  for (vtkIdType p = 0; p < e->GetNumberOfTuples(); ++p)
  {
    mismatches += e->GetComponent(p, 0) != a->GetComponent(p, 0);
  }
  EXPECT_EQ(mismatches, 0);
}

std::string ReadError(const std::string& path)
{
  std::string error;
  vtkSmartPointer<vtkImageData> image = ReadScan(path, &error);
  EXPECT_EQ(image, nullptr) << path << " should not read";
  EXPECT_FALSE(error.empty());
  return error;
}
}

TEST(ScanIO, EveryFormatRoundTripsGeometryAndValues)
{
  const std::string dir = TempDirectory("roundtrip");
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(Rotated());
  // Distinct names: the .nhdr and the .mhd would both keep their voxels in <name>.raw.
  for (const char* name : { "a.nrrd", "b.nhdr", "c.mha", "d.mhd", "e.nii", "f.nii.gz" })
  {
    SCOPED_TRACE(name);
    const std::string path = dir + "/" + name;
    WriteScan(ct, path);
    // NIfTI keeps geometry in single precision.
    ExpectSameImage(ct, ReadScan(path), 1e-5);
  }
  // Nothing but the outputs (and the detached data files) is left behind.
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir))
  {
    EXPECT_NE(entry.path().filename().string()[0], '.') << entry.path();
    ++files;
  }
  EXPECT_EQ(files, 8u); // 6 outputs + the .nhdr's and the .mhd's data files
}

TEST(ScanIO, DICOMSeriesRoundTrips)
{
  const std::string dir = TempDirectory("dicom") + "/ct.dcm";
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(Rotated());
  WriteScan(ct, dir);
  std::size_t slices = 0;
  for (const auto& entry : fs::directory_iterator(dir))
  {
    slices += entry.path().extension() == ".dcm";
  }
  EXPECT_EQ(slices, 16u);
  vtkNew<vtkChainMailScanReader> reader;
  reader->SetFileName(dir.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetLastError(), "");
  EXPECT_EQ(reader->GetFormat(), "DICOM");
  ExpectSameImage(ct, reader->GetOutput(), 1e-4);
}

TEST(ScanIO, DICOMSeriesWrittenAgainReplacesTheOldFiles)
{
  const std::string dir = TempDirectory("rewrite") + "/ct.dcm";
  WriteScan(MakeCTPhantom(), dir);
  PhantomGeometry shorter;
  shorter.Dims[2] = 5;
  vtkSmartPointer<vtkImageData> second = MakeCTPhantom(shorter);
  WriteScan(second, dir);
  ExpectSameImage(second, ReadScan(dir), 1e-4);
}

TEST(ScanIO, DirectoryWithSeveralSeriesNeedsAPick)
{
  const std::string dir = TempDirectory("series") + "/two.dcm";
  vtkSmartPointer<vtkImageData> first = MakeCTPhantom();
  PhantomGeometry small;
  small.Dims[2] = 6;
  vtkSmartPointer<vtkImageData> second = MakeRamp(VTK_SHORT, small);
  WriteScan(first, dir, "A", "first");
  WriteScan(second, dir, "B", "second");

  vtkNew<vtkChainMailScanReader> reader;
  reader->SetFileName(dir.c_str());
  std::vector<vtkChainMailScanReader::SeriesInfo> series;
  ASSERT_TRUE(reader->GetSeries(series));
  ASSERT_EQ(series.size(), 2u);
  const std::string error = ReadError(dir);
  EXPECT_NE(error.find("holds 2 DICOM series"), std::string::npos) << error;
  EXPECT_NE(error.find(series[0].Identifier), std::string::npos) << error;

  for (int index = 0; index < 2; ++index)
  {
    vtkSmartPointer<vtkImageData> image = ReadScan(dir, nullptr, index);
    ASSERT_NE(image, nullptr);
    const bool isFirst = series[index].Description == "first";
    EXPECT_EQ(image->GetDimensions()[2], isFirst ? 16 : 6);
    ExpectSameImage(isFirst ? first : second, image, 1e-4);
  }
  // By UID: the identifier, or the SeriesInstanceUID it starts with.
  const std::string uid = series[1].Identifier.substr(0, series[1].Identifier.find('.', 10));
  vtkSmartPointer<vtkImageData> byUID = ReadScan(dir, nullptr, -1, series[1].Identifier);
  ASSERT_NE(byUID, nullptr);
  EXPECT_NE(ReadError(dir + "/../missing-dir").find("does not exist"), std::string::npos);
  std::string error2;
  EXPECT_EQ(ReadScan(dir, &error2, 7), nullptr);
  EXPECT_NE(error2.find("no series 7"), std::string::npos) << error2;
  EXPECT_EQ(ReadScan(dir, &error2, -1, "9.9.9"), nullptr);
  EXPECT_NE(error2.find("has no DICOM series 9.9.9"), std::string::npos) << error2;
  (void)uid;
}

TEST(ScanIO, NIfTIWithRescaleIsNotTruncated)
{
  // CT in NIfTI often stores int16 with scl_inter = -1024: ITK then reports float voxels,
  // twice the bytes the file holds.
  const std::string dir = TempDirectory("rescale");
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  const std::string path = dir + "/ct.nii";
  WriteScan(ct, path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const float slope = 1.0f, inter = -1024.0f;
    f.seekp(112);
    f.write(reinterpret_cast<const char*>(&slope), 4);
    f.write(reinterpret_cast<const char*>(&inter), 4);
  }
  ASSERT_EQ(std::system(("gzip -k -f " + path).c_str()), 0);
  for (const std::string& name : { path, path + ".gz" })
  {
    SCOPED_TRACE(name);
    std::string error;
    vtkSmartPointer<vtkImageData> image = ReadScan(name, &error);
    ASSERT_NE(image, nullptr) << error;
    vtkDataArray* a = image->GetPointData()->GetScalars();
    vtkDataArray* e = ct->GetPointData()->GetScalars();
    for (vtkIdType p = 0; p < e->GetNumberOfTuples(); p += 97)
    {
      ASSERT_EQ(a->GetComponent(p, 0), e->GetComponent(p, 0) - 1024);
    }
  }
  // Cut short, both still fail.
  Truncate(path, FileSize(path) - 100);
  ReadError(path);
  Truncate(path + ".gz", FileSize(path + ".gz") - 100);
  ReadError(path + ".gz");
}

TEST(ScanIO, VoxelTypesAreKept)
{
  const std::string dir = TempDirectory("types");
  for (int type : { VTK_UNSIGNED_CHAR, VTK_SIGNED_CHAR, VTK_UNSIGNED_SHORT, VTK_SHORT,
         VTK_UNSIGNED_INT, VTK_INT, VTK_FLOAT, VTK_DOUBLE })
  {
    vtkSmartPointer<vtkImageData> ramp = MakeRamp(type);
    SCOPED_TRACE(ramp->GetPointData()->GetScalars()->GetDataTypeAsString());
    for (const char* ext : { ".mha", ".nrrd", ".nii.gz" })
    {
      const std::string path = dir + "/ramp" + std::to_string(type) + ext;
      WriteScan(ramp, path);
      ExpectSameImage(ramp, ReadScan(path), 1e-5);
    }
  }
}

TEST(ScanIO, TwoDimensionalImageIsOneSlice)
{
  const std::string path = TempDirectory("2d") + "/slice.mha";
  WriteText(path,
    "ObjectType = Image\nNDims = 2\nDimSize = 4 3\nElementSpacing = 0.5 2\nElementType = "
    "MET_UCHAR\nElementDataFile = LOCAL\n" +
      std::string(12, '\x07'));
  vtkSmartPointer<vtkImageData> image = ReadScan(path);
  ASSERT_NE(image, nullptr);
  EXPECT_EQ(image->GetDimensions()[0], 4);
  EXPECT_EQ(image->GetDimensions()[1], 3);
  EXPECT_EQ(image->GetDimensions()[2], 1);
  EXPECT_EQ(image->GetSpacing()[1], 2.0);
  EXPECT_EQ(image->GetPointData()->GetScalars()->GetComponent(11, 0), 7.0);
}

TEST(ScanIO, BadFilesGetClearErrors)
{
  const std::string dir = TempDirectory("bad");
  EXPECT_NE(ReadError(dir + "/missing.nrrd").find("does not exist"), std::string::npos);
  WriteText(dir + "/empty.nii", "");
  EXPECT_NE(ReadError(dir + "/empty.nii").find("empty file"), std::string::npos);
  WriteText(dir + "/notes.txt", "hello");
  EXPECT_NE(ReadError(dir + "/notes.txt").find("unsupported file type"), std::string::npos);
  WriteText(dir + "/garbage.nrrd", "NRRD0004\nthis is not a header\n\n\x01\x02");
  ReadError(dir + "/garbage.nrrd");
  WriteText(dir + "/garbage.nii", std::string(400, 'x'));
  ReadError(dir + "/garbage.nii");

  // Truncated files of every format (data cut short, or the header itself cut).
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  for (const char* name : { "t.nrrd", "t.mha", "t.nii", "t.nii.gz" })
  {
    SCOPED_TRACE(name);
    const std::string path = dir + "/" + name;
    WriteScan(ct, path);
    Truncate(path, FileSize(path) * 6 / 10);
    ReadError(path);
    Truncate(path, 40);
    ReadError(path);
  }
  WriteScan(ct, dir + "/d.nhdr");
  Truncate(dir + "/d.raw", FileSize(dir + "/d.raw") / 2);
  ReadError(dir + "/d.nhdr");
  WriteScan(ct, dir + "/m.mhd");
  Truncate(dir + "/m.raw", FileSize(dir + "/m.raw") / 2);
  ReadError(dir + "/m.mhd");
}

TEST(ScanIO, BadDirectoriesGetClearErrors)
{
  const std::string empty = TempDirectory("empty-dir");
  EXPECT_NE(ReadError(empty).find("empty directory"), std::string::npos);
  const std::string other = TempDirectory("not-dicom");
  WriteText(other + "/a.txt", "not a DICOM file");
  WriteText(other + "/b.dcm", std::string(300, 'z'));
  EXPECT_NE(ReadError(other).find("none of them DICOM"), std::string::npos) << ReadError(other);

  // A series with one slice cut short.
  const std::string series = TempDirectory("cut") + "/s.dcm";
  WriteScan(MakeCTPhantom(), series);
  const std::string slice = series + "/IM0005.dcm";
  Truncate(slice, FileSize(slice) / 2);
  ReadError(series);
}

TEST(ScanIO, VectorAnd4DImagesAreRefused)
{
  const std::string dir = TempDirectory("shape");
  WriteText(dir + "/rgb.mha",
    "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementNumberOfChannels = 3\n"
    "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n" +
      std::string(24, '\x01'));
  const std::string vector = ReadError(dir + "/rgb.mha");
  EXPECT_NE(vector.find("3 components per voxel"), std::string::npos) << vector;
  WriteText(dir + "/t.mha",
    "ObjectType = Image\nNDims = 4\nDimSize = 2 2 2 3\nElementType = MET_UCHAR\n"
    "ElementDataFile = LOCAL\n" +
      std::string(24, '\x01'));
  const std::string fourD = ReadError(dir + "/t.mha");
  EXPECT_NE(fourD.find("4D image (2x2x2x3)"), std::string::npos) << fourD;
}

TEST(ScanIO, TooLargeIsRefusedBeforeAllocating)
{
  const std::string path = TempDirectory("huge") + "/huge.mha";
  WriteText(path,
    "ObjectType = Image\nNDims = 3\nDimSize = 40000 40000 40000\nElementType = MET_SHORT\n"
    "ElementDataFile = LOCAL\n" +
      std::string(64, '\0'));
  const auto start = std::chrono::steady_clock::now();
  const std::string error = ReadError(path);
  EXPECT_NE(error.find("needs 116.4 TiB, more than the"), std::string::npos) << error;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);

  // And with an explicit ceiling.
  const std::string small = TempDirectory("ceiling") + "/ct.nrrd";
  WriteScan(MakeCTPhantom(), small);
  vtkNew<vtkChainMailScanReader> reader;
  reader->SetFileName(small.c_str());
  reader->SetMaximumBytes(1000);
  reader->Update();
  EXPECT_NE(reader->GetLastError().find("more than the 1000 bytes allowed"), std::string::npos)
    << reader->GetLastError();
  EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 0);
}
