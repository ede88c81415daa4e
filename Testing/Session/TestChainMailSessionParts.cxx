// The session's parts on their own (MOVES lists: Testing/Unit): recent files, undo history,
// ITK-SNAP labels.
#include "vtkChainMailRecentFiles.h"
#include "vtkChainMailTissueTable.h"
#include "vtkChainMailUndoHistory.h"
#include "vtkNew.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace
{
std::string TempDir(const std::string& name)
{
  const auto dir = std::filesystem::temp_directory_path() /
    ("chainmail_session_" + name + "_" +
      std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}
}

TEST(RecentFiles, OrderedDeduplicatedCapped)
{
  vtkNew<vtkChainMailRecentFiles> recent;
  recent->SetMaximumNumberOfFiles(3);
  recent->Add("/data/a.nii");
  recent->Add("/data/b.nii", vtkChainMailRecentFiles::LABELS);
  recent->Add("/data/x/../a.nii"); // the same file as the first
  ASSERT_EQ(recent->GetNumberOfFiles(), 2);
  EXPECT_EQ(recent->GetFile(0), "/data/a.nii");
  EXPECT_EQ(recent->GetFile(1), "/data/b.nii");
  recent->Add("/data/c.nii");
  recent->Add("/data/d/");
  ASSERT_EQ(recent->GetNumberOfFiles(), 3);
  EXPECT_EQ(recent->GetFile(0), "/data/d");
  EXPECT_EQ(recent->GetFile(2), "/data/a.nii"); // b dropped as the oldest
  recent->Add("");
  EXPECT_EQ(recent->GetNumberOfFiles(), 3);

  vtkNew<vtkChainMailRecentFiles> back;
  back->FromText(recent->ToText() + "garbage line\nsession\t/data/d\n");
  ASSERT_EQ(back->GetNumberOfFiles(), 3);
  for (int n = 0; n < 3; ++n)
  {
    EXPECT_EQ(back->GetFile(n), recent->GetFile(n));
    EXPECT_EQ(back->GetEntry(n).Kind, recent->GetEntry(n).Kind);
  }
  EXPECT_TRUE(back->Remove("/data/c.nii"));
  EXPECT_FALSE(back->Remove("/data/c.nii"));
  EXPECT_EQ(back->RemoveMissing(), 2); // /data/d and /data/a.nii do not exist here
  EXPECT_EQ(back->GetNumberOfFiles(), 0);
}

namespace
{
vtkChainMailUndoHistory::Record MakeRecord(const std::string& label, int n)
{
  vtkChainMailUndoHistory::Record r;
  r.Label = label;
  for (int m = 0; m < n; ++m)
  {
    r.Ids.push_back(m);
    r.Before.insert(r.Before.end(), { 0.0, 0.0, 0.0 });
    r.After.insert(r.After.end(), { 1.0, 1.0, 1.0 });
  }
  return r;
}
}

TEST(UndoHistory, UndoRedoAndPushClearsRedo)
{
  vtkNew<vtkChainMailUndoHistory> h;
  EXPECT_FALSE(h->CanUndo());
  EXPECT_EQ(h->Undo(), nullptr);
  h->Push(vtkChainMailUndoHistory::Record()); // empty: ignored
  EXPECT_FALSE(h->CanUndo());
  h->Push(MakeRecord("Drag", 2));
  h->Push(MakeRecord("Pin", 1));
  EXPECT_EQ(h->GetUndoLabel(), "Pin");
  const auto* r = h->Undo();
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->Label, "Pin");
  EXPECT_EQ(h->GetRedoLabel(), "Pin");
  EXPECT_EQ(h->GetUndoLabel(), "Drag");
  r = h->Redo();
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->Label, "Pin");
  h->Undo();
  h->Push(MakeRecord("Reset", 3));
  EXPECT_FALSE(h->CanRedo());
  EXPECT_EQ(h->GetNumberOfUndoSteps(), 2);
}

TEST(UndoHistory, BoundedMemoryDropsTheOldest)
{
  vtkNew<vtkChainMailUndoHistory> h;
  const size_t one = MakeRecord("Drag 0", 1000).GetBytes();
  h->SetMaximumBytes(3 * one + one / 2);
  for (int n = 0; n < 10; ++n)
  {
    h->Push(MakeRecord("Drag " + std::to_string(n), 1000));
  }
  EXPECT_EQ(h->GetNumberOfUndoSteps(), 3);
  EXPECT_LE(h->GetBytes(), h->GetMaximumBytes());
  EXPECT_EQ(h->GetUndoRecords().front().Label, "Drag 7");
  h->SetMaximumSteps(1);
  EXPECT_EQ(h->GetNumberOfUndoSteps(), 1);
  EXPECT_EQ(h->GetUndoLabel(), "Drag 9");
}

namespace
{
const char* const ITKSnapFile = R"(################################################
# ITK-SnAP Label Description File
# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL
################################################
    0     0    0    0        0  0  0    "Clear Label"
    1   255    0    0        1  1  1    "Skull, \"outer\" table"
    2     0  255    0     0.5  1  0    "grey matter"
   # an indented comment
    7    10   20   30        1  0  0    "new label with  spaces"
)";
}

TEST(ITKSnapLabels, ImportSetsNamesAndColoursKeepsMaterials)
{
  vtkNew<vtkChainMailTissueTable> table;
  vtkChainMailTissueTable::Tissue t;
  t.Label = 1;
  t.Name = "bone";
  t.Compression[0] = t.Compression[1] = t.Compression[2] = 0.99;
  t.Stretch[0] = t.Stretch[1] = t.Stretch[2] = 1.01;
  ASSERT_TRUE(table->SetTissue(t));
  t.Label = 2;
  ASSERT_TRUE(table->SetTissue(t));
  ASSERT_TRUE(table->ParseITKSnapLabels(ITKSnapFile)) << table->GetLastError();
  ASSERT_EQ(table->GetNumberOfTissues(), 3);
  const auto* one = table->FindTissue(1);
  ASSERT_NE(one, nullptr);
  // Quotes inside a name stay (the name ends at the last quote of the line).
  EXPECT_EQ(one->Name, "Skull, \\\"outer\\\" table");
  EXPECT_DOUBLE_EQ(one->Color[0], 1.0);
  EXPECT_DOUBLE_EQ(one->Color[1], 0.0);
  EXPECT_DOUBLE_EQ(one->Compression[0], 0.99); // material kept
  const auto* seven = table->FindTissue(7);
  ASSERT_NE(seven, nullptr);
  EXPECT_EQ(seven->Name, "new label with  spaces");
  EXPECT_DOUBLE_EQ(seven->Color[2], 30 / 255.0);
  EXPECT_DOUBLE_EQ(seven->Compression[0], vtkChainMailTissueTable::Tissue().Compression[0]);
  EXPECT_EQ(table->FindTissue(0), nullptr);
}

TEST(ITKSnapLabels, ExportImportRoundTrip)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ReadJSON(CHAINMAIL_SOURCE_DIR "/Data/tissues/mr_head_kmeans.json"))
    << table->GetLastError();
  const std::string dir = TempDir("itksnap");
  ASSERT_TRUE(table->WriteITKSnapLabels(dir + "/labels.txt")) << table->GetLastError();
  vtkNew<vtkChainMailTissueTable> back;
  ASSERT_TRUE(back->ReadITKSnapLabels(dir + "/labels.txt")) << back->GetLastError();
  ASSERT_EQ(back->GetNumberOfTissues(), table->GetNumberOfTissues());
  for (int n = 0; n < table->GetNumberOfTissues(); ++n)
  {
    const auto& a = table->GetTissue(n);
    const auto* b = back->FindTissue(a.Label);
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(b->Name, a.Name);
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_NEAR(b->Color[c], a.Color[c], 0.5 / 255.0 + 1e-12); // 8-bit colour
    }
  }
  EXPECT_EQ(back->ToITKSnapLabels(), table->ToITKSnapLabels());
  std::filesystem::remove_all(dir);
}

TEST(ITKSnapLabels, BadLinesFailNamingTheLineAndChangeNothing)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseITKSnapLabels("1 1 2 3 1 1 1 \"one\"\n"));
  const std::string before = table->ToJSON();
  const std::pair<const char*, const char*> bad[] = {
    { "1 1 2 3 1 1 1 \"one\"\n2 300 0 0 1 1 1 \"too red\"\n", "line 2" },
    { "2 0 0 0 1 1 1 no quotes\n", "quoted" },
    { "2 0 0 0 1 1\n", "expected IDX" },
    { "2 0 0 0 1.5 1 1 \"a\"\n", "opacity" },
    { "-2 0 0 0 1 1 1 \"a\"\n", "label index" },
    { "2 0 0 0 1 1 1 \"a\"\n2 0 0 0 1 1 1 \"b\"\n", "twice" },
    { "2 0 0 0 1 2 1 \"a\"\n", "flags" },
    { "2 0 0 0 1 1 1 \"a\" trailing\n", "quoted" },
    { "# only comments\n", "no label lines" },
  };
  for (const auto& [text, expected] : bad)
  {
    EXPECT_FALSE(table->ParseITKSnapLabels(text)) << text;
    EXPECT_NE(table->GetLastError().find(expected), std::string::npos)
      << text << " -> " << table->GetLastError();
    EXPECT_EQ(table->ToJSON(), before);
  }
  EXPECT_FALSE(table->ReadITKSnapLabels("/nonexistent/labels.txt"));
}

TEST(TissueVisibility, JSONVisibleFlagDefaultsTrueAndRoundTrips)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseJSON(R"({"tissues": [{"label": 1, "name": "air", "visible": false},
    {"label": 2, "name": "bone"}]})"))
    << table->GetLastError();
  ASSERT_NE(table->FindTissue(1), nullptr);
  EXPECT_FALSE(table->FindTissue(1)->Visible);
  EXPECT_TRUE(table->FindTissue(2)->Visible);
  vtkNew<vtkChainMailTissueTable> back;
  ASSERT_TRUE(back->ParseJSON(table->ToJSON())) << back->GetLastError();
  EXPECT_FALSE(back->FindTissue(1)->Visible);
  EXPECT_TRUE(back->FindTissue(2)->Visible);
  EXPECT_FALSE(back->ParseJSON(R"({"tissues": [{"label": 1, "visible": "no"}]})"));
  EXPECT_NE(back->GetLastError().find("visible"), std::string::npos) << back->GetLastError();
}

TEST(TissueVisibility, ITKSnapVISColumnReadAndWritten)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(table->ParseITKSnapLabels("    0 0 0 0 0 0 0 \"Clear Label\"\n"
                                        "    1 20 20 20 1 0 0 \"air\"\n"
                                        "    2 200 10 10 1 1 1 \"muscle\"\n"))
    << table->GetLastError();
  EXPECT_FALSE(table->FindTissue(1)->Visible);
  EXPECT_TRUE(table->FindTissue(2)->Visible);
  vtkNew<vtkChainMailTissueTable> back;
  ASSERT_TRUE(back->ParseITKSnapLabels(table->ToITKSnapLabels())) << back->GetLastError();
  EXPECT_FALSE(back->FindTissue(1)->Visible);
  EXPECT_TRUE(back->FindTissue(2)->Visible);
}

TEST(TissueVisibility, TheDefaultHeadTableHidesOnlyTheAir)
{
  vtkNew<vtkChainMailTissueTable> table;
  ASSERT_TRUE(
    table->ReadJSON(std::string(CHAINMAIL_SOURCE_DIR) + "/Data/tissues/mr_head_kmeans.json"))
    << table->GetLastError();
  for (int t = 0; t < table->GetNumberOfTissues(); ++t)
  {
    EXPECT_EQ(table->GetTissue(t).Visible, table->GetTissue(t).Label != 1)
      << table->GetTissue(t).Name;
  }
}
