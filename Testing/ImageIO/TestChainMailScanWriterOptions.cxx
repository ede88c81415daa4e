// vtkChainMailScanWriter's Compress and Modality: each setter changes what is written.
#include "ChainMailScanPhantom.h"
#include "vtkChainMailScanReader.h"
#include "vtkChainMailScanWriter.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace chainmail_test;

namespace
{
void Write(vtkImageData* image, const std::string& path, bool compress, const char* modality)
{
  vtkNew<vtkChainMailScanWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(path.c_str());
  writer->SetCompress(compress);
  EXPECT_EQ(writer->GetCompress(), compress);
  if (modality)
  {
    writer->SetModality(modality);
    EXPECT_STREQ(writer->GetModality(), modality);
  }
  writer->SetDICOMSeries(path.size() > 4 && path.compare(path.size() - 4, 4, ".dcm") == 0);
  writer->Write();
  ASSERT_EQ(writer->GetLastError(), "") << path;
}

std::string Head(const std::string& path, std::size_t bytes)
{
  std::ifstream in(path, std::ios::binary);
  std::string text(bytes, '\0');
  in.read(&text[0], static_cast<std::streamsize>(bytes));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text;
}

void ExpectSameVoxels(vtkImageData* a, vtkImageData* b)
{
  ASSERT_NE(b, nullptr);
  vtkDataArray* x = a->GetPointData()->GetScalars();
  vtkDataArray* y = b->GetPointData()->GetScalars();
  ASSERT_EQ(x->GetNumberOfTuples(), y->GetNumberOfTuples());
  for (vtkIdType n = 0; n < x->GetNumberOfTuples(); ++n)
  {
    ASSERT_EQ(x->GetComponent(n, 0), y->GetComponent(n, 0)) << "voxel " << n;
  }
}
}

TEST(ScanWriter, CompressGzipsTheVoxelsWhereTheFormatAllows)
{
  const std::string dir = TempDirectory("writer-compress");
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom();
  struct Case
  {
    const char* Name;
    const char* Raw;  // what the header says without compression
    const char* Gzip; // and with it
  };
  for (const Case& c : { Case{ ".nrrd", "encoding: raw", "encoding: gzip" },
         Case{ ".mha", "CompressedData = False", "CompressedData = True" } })
  {
    SCOPED_TRACE(c.Name);
    const std::string plain = dir + "/plain" + c.Name;
    const std::string packed = dir + "/packed" + c.Name;
    Write(ct, plain, false, nullptr);
    Write(ct, packed, true, nullptr);
    EXPECT_NE(Head(plain, 1024).find(c.Raw), std::string::npos) << Head(plain, 1024);
    EXPECT_NE(Head(packed, 1024).find(c.Gzip), std::string::npos) << Head(packed, 1024);
    // The phantom is piecewise constant: gzip shrinks it well below the raw size.
    EXPECT_LT(std::filesystem::file_size(packed) * 2, std::filesystem::file_size(plain));
    ExpectSameVoxels(ct, ReadScan(packed));
    ExpectSameVoxels(ct, ReadScan(plain));
  }
}

TEST(ScanWriter, ModalityIsWrittenIntoTheDICOMSeries)
{
  const std::string dir = TempDirectory("writer-modality");
  PhantomGeometry small;
  small.Dims[2] = 4;
  vtkSmartPointer<vtkImageData> ct = MakeCTPhantom(small);
  for (const char* modality : { "MR", "CT", static_cast<const char*>(nullptr) })
  {
    const std::string series = dir + "/" + (modality ? modality : std::string("default")) + ".dcm";
    Write(ct, series, false, modality);
    vtkNew<vtkChainMailScanReader> reader;
    reader->SetFileName(series.c_str());
    std::vector<vtkChainMailScanReader::SeriesInfo> found;
    ASSERT_TRUE(reader->GetSeries(found)) << reader->GetLastError();
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].Modality, modality ? modality : "CT"); // CT by default
  }
}
