// The viewer's command line and its VTK message routing, without a display.
#include "ChainMailViewerOptions.h"
#include "ChainMailViewerOutputWindow.h"

#include "vtkChainMailSession.h"
#include "vtkImageData.h"
#include "vtkNew.h"

#include <gtest/gtest.h>

namespace
{
ChainMailViewerOptions Parse(
  std::vector<std::string> args, bool expectOk = true, std::string* error = nullptr)
{
  ChainMailViewerOptions o;
  std::string why;
  EXPECT_EQ(o.Parse(args, why), expectOk) << why;
  if (error)
  {
    *error = why;
  }
  return o;
}
}

TEST(ViewerOptions, NoArgumentsOpenTheDefaultDataset)
{
  ChainMailViewerOptions o = Parse({});
  EXPECT_TRUE(o.OpenDefault());
  EXPECT_FALSE(o.Quit);
  EXPECT_EQ(o.Stride, 0);
}

TEST(ViewerOptions, EveryOptionOfIssue9)
{
  ChainMailViewerOptions o = Parse({ "head.nii.gz", "-s", "labels.nii.gz", "-l", "table.json",
    "--stride", "2", "--play", "moves.txt", "--screenshot", "out.png", "--quit" });
  EXPECT_EQ(o.Scan, "head.nii.gz");
  EXPECT_EQ(o.Labels, "labels.nii.gz");
  EXPECT_EQ(o.Tissues, "table.json");
  EXPECT_EQ(o.Stride, 2);
  EXPECT_EQ(o.Play, "moves.txt");
  EXPECT_EQ(o.Screenshot, "out.png");
  EXPECT_TRUE(o.Quit);
  EXPECT_FALSE(o.OpenDefault());

  o = Parse(
    { "-g", "ct.nrrd", "--labels", "l.nrrd", "--tissues", "snap.txt", "--session", "s.json" });
  EXPECT_EQ(o.Scan, "ct.nrrd");
  EXPECT_EQ(o.Labels, "l.nrrd");
  EXPECT_EQ(o.Tissues, "snap.txt");
  EXPECT_EQ(o.Session, "s.json");
  o = Parse({ "--size", "1280x800" });
  EXPECT_EQ(o.Width, 1280);
  EXPECT_EQ(o.Height, 800);
}

TEST(ViewerOptions, UsageErrorsNameTheProblem)
{
  std::string why;
  Parse({ "--stride" }, false, &why);
  EXPECT_NE(why.find("--stride needs a value"), std::string::npos);
  Parse({ "--stride", "0" }, false, &why);
  EXPECT_NE(why.find("1 to 64"), std::string::npos);
  Parse({ "--stride", "2x" }, false, &why);
  EXPECT_NE(why.find("2x"), std::string::npos);
  Parse({ "--frobnicate" }, false, &why);
  EXPECT_NE(why.find("unknown option --frobnicate"), std::string::npos);
  Parse({ "a.nii", "b.nii" }, false, &why);
  EXPECT_NE(why.find("more than one scan"), std::string::npos);
  Parse({ "--size", "10x10" }, false, &why);
  EXPECT_NE(why.find("WIDTHxHEIGHT"), std::string::npos);
  // Labels without a scan are not paired with the default head.
  Parse({ "-s", "labels.nii.gz" }, false, &why);
  EXPECT_NE(why.find("needs its scan"), std::string::npos) << why;
  Parse({ "--session", "s.json", "--labels", "labels.nii.gz" }, false, &why);
  EXPECT_NE(why.find("needs its scan"), std::string::npos) << why;
  Parse({ "scan.nii.gz", "-s", "labels.nii.gz" });
  // The screenshot is a PNG: another name is a usage error, not a PNG under that name.
  Parse({ "--screenshot", "x.txt" }, false, &why);
  EXPECT_NE(why.find("\"x.txt\" must end in .png"), std::string::npos) << why;
  Parse({ "--screenshot", "png" }, false, &why);
  EXPECT_NE(why.find("must end in .png"), std::string::npos) << why;
  EXPECT_EQ(Parse({ "--screenshot", "Out.PNG" }).Screenshot, "Out.PNG");
}

// Scripted runs print each error once, on one line, without vtkLogger's colour codes.
TEST(ViewerOutputWindow, EachVTKMessageIsOnePlainLineAndSessionErrorsAreLeftToTheReporter)
{
  EXPECT_EQ(ChainMailViewerOutputWindow::OneLine("error",
              "ERROR: In /src/vtkFoo.cxx, line 12\nvtkImageData (0x55aa01): bad\nthing\n\n"),
    "ChainMailViewer: VTK error: vtkImageData: bad thing\n");
  EXPECT_EQ(ChainMailViewerOutputWindow::OneLine("error",
              "ERROR: In /src/vtkChainMailSession.cxx, line 123\nvtkChainMailSession "
              "(0x1): reported by the window\n"),
    "");

  ChainMailViewerOutputWindow::Install();
  ::testing::internal::CaptureStderr();
  vtkNew<vtkImageData> image;
  vtkErrorWithObjectMacro(image, << "first line\nsecond line");
  vtkNew<vtkChainMailSession> session;
  EXPECT_FALSE(session->LoadScan("/no/such/scan.nii.gz"));
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "ChainMailViewer: VTK error: vtkImageData: first line second line\n");
  EXPECT_EQ(out.find('\x1b'), std::string::npos);
  EXPECT_FALSE(session->GetLastError().empty());
}
