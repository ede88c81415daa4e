#include "vtkChainMailScanWriter.h"

#include "vtkChainMailImageIOPipeline.h"
#include "vtkChainMailOutputFile.h"
#include "vtkChainMailScanITK.h"
#include "vtkDataArray.h"
#include "vtkErrorCode.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"

vtkStandardNewMacro(vtkChainMailScanWriter);

//------------------------------------------------------------------------------
vtkChainMailScanWriter::vtkChainMailScanWriter()
{
  this->SetFilePrefix("IM");
  this->SetModality("CT");
  this->SetSeriesDescription("ChainMail");
}

vtkChainMailScanWriter::~vtkChainMailScanWriter()
{
  this->SetFileName(nullptr);
  this->SetFilePrefix(nullptr);
  this->SetModality(nullptr);
  this->SetSeriesDescription(nullptr);
}

vtkImageData* vtkChainMailScanWriter::GetInput()
{
  return vtkImageData::SafeDownCast(this->Superclass::GetInput());
}

int vtkChainMailScanWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

//------------------------------------------------------------------------------
void vtkChainMailScanWriter::WriteData()
{
  this->LastError.clear();
  // The ITK layer indexes voxels from 0.
  vtkSmartPointer<vtkImageData> image =
    this->GetInput() ? vtkChainMailImageIOPipeline::ZeroBased(this->GetInput()) : nullptr;
  std::string why;
  bool ok = false;
  if (!this->FileName || !*this->FileName)
  {
    why = "no file name";
  }
  else if (!image || image->GetNumberOfPoints() == 0)
  {
    why = "the input image is empty";
  }
  else if (!image->GetPointData()->GetScalars() ||
    image->GetPointData()->GetScalars()->GetNumberOfComponents() != 1)
  {
    why = "the image has no scalars of one component to write";
  }
  else
  {
    // Staged beside the output and renamed into place only when whole (by the caller, for a
    // staged output).
    vtkSmartPointer<vtkChainMailOutputFile> output = this->StagedOutput;
    if (!output)
    {
      output = vtkSmartPointer<vtkChainMailOutputFile>::New();
      output->SetDirectory(this->DICOMSeries);
      for (const auto& p : this->ProtectedPaths)
      {
        output->AddProtectedPath(p.first, p.second);
      }
    }
    if (!this->StagedOutput && !output->Open(this->FileName))
    {
      this->LastError = output->GetLastError();
    }
    else if (output->GetTemporaryPath().empty())
    {
      why = "the staged output is not open";
    }
    else
    {
      if (this->DICOMSeries)
      {
        output->SetReplacedPrefix(this->FilePrefix ? this->FilePrefix : "");
        ok = vtkChainMailScanITK::WriteSeries(image, output->GetTemporaryPath(),
          this->FilePrefix ? this->FilePrefix : "", this->Modality ? this->Modality : "",
          this->SeriesDescription ? this->SeriesDescription : "", why);
      }
      else
      {
        ok = vtkChainMailScanITK::WriteFile(image, output->GetTemporaryPath(), this->Compress, why);
      }
      if (ok && !this->StagedOutput && !output->Commit())
      {
        ok = false;
        this->LastError = output->GetLastError();
      }
    }
  }
  if (!ok)
  {
    if (this->LastError.empty())
    {
      this->LastError =
        std::string("cannot write ") + (this->FileName ? this->FileName : "") + ": " + why;
    }
    this->SetErrorCode(vtkErrorCode::CannotOpenFileError);
    vtkErrorMacro(<< this->LastError);
  }
}

void vtkChainMailScanWriter::SetStagedOutput(vtkChainMailOutputFile* output)
{
  if (this->StagedOutput != output)
  {
    this->StagedOutput = output;
    this->Modified();
  }
}

void vtkChainMailScanWriter::AddProtectedPath(const std::string& path, const std::string& role)
{
  this->ProtectedPaths.emplace_back(path, role);
}

//------------------------------------------------------------------------------
void vtkChainMailScanWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "DICOMSeries: " << this->DICOMSeries << "\n";
  os << indent << "FilePrefix: " << (this->FilePrefix ? this->FilePrefix : "(none)") << "\n";
  os << indent << "Modality: " << (this->Modality ? this->Modality : "(none)") << "\n";
  os << indent
     << "SeriesDescription: " << (this->SeriesDescription ? this->SeriesDescription : "(none)")
     << "\n";
  os << indent << "Compress: " << this->Compress << "\n";
  os << indent << "StagedOutput: " << (this->StagedOutput ? "set" : "(none)") << "\n";
}
