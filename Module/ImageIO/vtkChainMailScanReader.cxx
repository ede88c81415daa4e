#include "vtkChainMailScanReader.h"

#include "vtkChainMailScanChecks.h"
#include "vtkChainMailScanITK.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <dirent.h>
#include <sys/stat.h>

vtkStandardNewMacro(vtkChainMailScanReader);

//------------------------------------------------------------------------------
vtkChainMailScanReader::vtkChainMailScanReader()
{
  this->SetNumberOfInputPorts(0);
}

vtkChainMailScanReader::~vtkChainMailScanReader()
{
  this->SetFileName(nullptr);
  this->SetSeriesIdentifier(nullptr);
}

//------------------------------------------------------------------------------
std::string vtkChainMailScanReader::GetFileFormat(const std::string& fileName)
{
  return vtkChainMailScanITK::FormatOfPath(fileName);
}

std::vector<std::string> vtkChainMailScanReader::GetDataFiles(const std::string& path)
{
  std::vector<std::string> files;
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
  {
    if (DIR* d = ::opendir(path.c_str()))
    {
      while (const dirent* e = ::readdir(d))
      {
        const std::string file = path + "/" + e->d_name;
        if (::stat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode))
        {
          files.push_back(file);
        }
      }
      ::closedir(d);
    }
    return files;
  }
  const std::string format = GetFileFormat(path);
  if (format == "MetaImage" || format == "NRRD")
  {
    files = vtkChainMailScanChecks::DataFiles(path, format);
  }
  return files;
}

//------------------------------------------------------------------------------
bool vtkChainMailScanReader::GetSeries(std::vector<SeriesInfo>& series)
{
  series.clear();
  std::vector<vtkChainMailScanITK::Series> found;
  if (!this->FileName)
  {
    this->LastError = "no file name";
    return false;
  }
  std::string why;
  this->Warnings.clear();
  if (!vtkChainMailScanITK::ListSeries(this->FileName, found, why, &this->Warnings))
  {
    this->LastError = std::string(this->FileName) + " " + why;
    return false;
  }
  for (const vtkChainMailScanITK::Series& s : found)
  {
    series.push_back(SeriesInfo{ s.Identifier, s.Description, s.Modality, s.Files });
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkChainMailScanReader::Read()
{
  this->Scan->Initialize();
  this->Format.clear();
  this->SeriesRead.clear();
  this->LastError.clear();
  this->Warnings.clear();
  if (!this->FileName || !*this->FileName)
  {
    this->LastError = "no file name";
    return false;
  }
  const std::string path = this->FileName;
  const double maxBytes =
    this->MaximumBytes > 0 ? this->MaximumBytes : vtkChainMailScanITK::PhysicalMemoryBytes();
  struct stat info;
  if (::stat(path.c_str(), &info) != 0)
  {
    this->LastError = path + " does not exist";
    return false;
  }
  std::string why;
  bool ok = false;
  if (S_ISDIR(info.st_mode))
  {
    ok = vtkChainMailScanITK::ReadSeries(path, this->SeriesIdentifier ? this->SeriesIdentifier : "",
      this->SeriesIndex, maxBytes, this->Scan, this->SeriesRead, why, &this->Warnings);
    this->Format = "DICOM";
  }
  else if (!S_ISREG(info.st_mode))
  {
    why = "is not a regular file (a device, FIFO or socket)";
  }
  else if (info.st_size == 0)
  {
    why = "is an empty file";
  }
  else
  {
    ok = vtkChainMailScanITK::ReadFile(path, maxBytes, this->Scan, why);
    this->Format = vtkChainMailScanITK::FormatOfPath(path);
  }
  if (!ok)
  {
    this->Scan->Initialize();
    this->Format.clear();
    this->LastError = path + " " + why;
  }
  return ok;
}

//------------------------------------------------------------------------------
int vtkChainMailScanReader::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  if (this->ReadTime < this->GetMTime())
  {
    this->ReadOk = this->Read();
    this->ReadTime.Modified();
    if (!this->ReadOk)
    {
      vtkErrorMacro(<< this->LastError);
    }
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  int extent[6] = { 0, -1, 0, -1, 0, -1 };
  if (this->ReadOk)
  {
    this->Scan->GetExtent(extent);
    outInfo->Set(vtkDataObject::SPACING(), this->Scan->GetSpacing(), 3);
    outInfo->Set(vtkDataObject::ORIGIN(), this->Scan->GetOrigin(), 3);
    outInfo->Set(vtkDataObject::DIRECTION(), this->Scan->GetDirectionMatrix()->GetData(), 9);
    vtkDataArray* scalars = this->Scan->GetPointData()->GetScalars();
    vtkDataObject::SetPointDataActiveScalarInfo(outInfo, scalars->GetDataType(), 1);
  }
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  return 1;
}

int vtkChainMailScanReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkImageData* output = vtkImageData::GetData(outputVector);
  if (!this->ReadOk)
  {
    output->Initialize();
    return 1;
  }
  output->ShallowCopy(this->Scan);
  return 1;
}

//------------------------------------------------------------------------------
void vtkChainMailScanReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent
     << "SeriesIdentifier: " << (this->SeriesIdentifier ? this->SeriesIdentifier : "(none)")
     << "\n";
  os << indent << "SeriesIndex: " << this->SeriesIndex << "\n";
  os << indent << "MaximumBytes: " << this->MaximumBytes << "\n";
  os << indent << "Format: " << this->Format << "\n";
  os << indent << "LastError: " << this->LastError << "\n";
}
