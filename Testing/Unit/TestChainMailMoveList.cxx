// The MOVES grammar (vtkChainMailMoveList), the one parser of the CLI, the viewer and the
// fuzzer: comments, blank lines, CRLF, refused numbers, extra fields, line numbers in errors.
#include "vtkChainMailMoveList.h"
#include "vtkNew.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace
{
std::string TempDir(const std::string& name)
{
  const auto dir = std::filesystem::temp_directory_path() /
    ("chainmail_movelist_" + name + "_" +
      std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// The error of parsing `text` as "m.txt" (empty when it parsed).
std::string ErrorOf(const std::string& text)
{
  vtkNew<vtkChainMailMoveList> list;
  return list->Parse(text, "m.txt") ? std::string() : list->GetLastError();
}
}

TEST(MoveList, MovesWithCommentsBlankLinesAndCRLF)
{
  vtkNew<vtkChainMailMoveList> moves;
  ASSERT_TRUE(moves->Parse(
    "# a drag\n\n   # indented comment\n\t\n 1 2 3 4.5 -6 7e-1 \r\n10\t0 0  +1 2 3\n", "m.txt"))
    << moves->GetLastError();
  ASSERT_EQ(moves->GetNumberOfEntries(), 2);
  const auto& first = moves->GetEntry(0);
  EXPECT_EQ(first.Kind, vtkChainMailMoveList::MOVE);
  EXPECT_EQ(first.Index[0], 1);
  EXPECT_EQ(first.Index[1], 2);
  EXPECT_EQ(first.Index[2], 3);
  EXPECT_DOUBLE_EQ(first.Target[0], 4.5);
  EXPECT_DOUBLE_EQ(first.Target[1], -6.0);
  EXPECT_DOUBLE_EQ(first.Target[2], 0.7);
  EXPECT_EQ(first.Line, 5);
  EXPECT_EQ(moves->GetEntry(1).Index[0], 10);
  EXPECT_DOUBLE_EQ(moves->GetEntry(1).Target[0], 1.0);
  EXPECT_EQ(moves->GetEntry(1).Line, 6);
  EXPECT_EQ(moves->GetSourceName(), "m.txt");
}

TEST(MoveList, EmptyTextIsAnEmptyList)
{
  vtkNew<vtkChainMailMoveList> moves;
  moves->AddMove(0, 0, 0, 1, 1, 1);
  ASSERT_TRUE(moves->Parse(""));
  EXPECT_EQ(moves->GetNumberOfEntries(), 0);
  ASSERT_TRUE(moves->Parse("# only a comment\n\n"));
  EXPECT_EQ(moves->GetNumberOfEntries(), 0);
}

TEST(MoveList, MalformedMovesNameTheLine)
{
  const std::string expected = "expected \"i j k x y z\", got ";
  EXPECT_EQ(
    ErrorOf("# header\n2 1 1 2.1 1 1\n1 2 3 4 5\n"), "m.txt:3: " + expected + "\"1 2 3 4 5\"");
  EXPECT_EQ(ErrorOf("2 1 1 2.1 1 1 7\n"), "m.txt:1: " + expected + "\"2 1 1 2.1 1 1 7\"");
  EXPECT_EQ(ErrorOf("\n1.5 1 1 2.1 1 1\n"), "m.txt:2: " + expected + "\"1.5 1 1 2.1 1 1\"");
  EXPECT_EQ(ErrorOf("2 1 1 2.1 one 1\n"), "m.txt:1: " + expected + "\"2 1 1 2.1 one 1\"");
  EXPECT_EQ(ErrorOf("2 1 1 2.1x 1 1\n"), "m.txt:1: " + expected + "\"2 1 1 2.1x 1 1\"");
  // A '#' after the fields is not a comment.
  EXPECT_EQ(ErrorOf("2 1 1 2.1 1 1 # drag\n").rfind("m.txt:1: expected", 0), 0u);
  // An index beyond int.
  EXPECT_EQ(ErrorOf("99999999999 0 0 1 1 1\n").rfind("m.txt:1: expected", 0), 0u);
  // Commas are not separators.
  EXPECT_EQ(ErrorOf("2,1,1,2.1,1,1\n").rfind("m.txt:1: expected", 0), 0u);
}

TEST(MoveList, HexadecimalIsRefused)
{
  // strtod reads hexadecimal floats and strtol with base 0 would read 0x10: a file means the
  // same to every reader, so both are malformed.
  for (const char* hex : { "0x10", "-0X1p4", "+0x2", "0x0" })
  {
    EXPECT_EQ(ErrorOf(std::string("2 1 1 ") + hex + " 1 1\n").rfind("m.txt:1: expected", 0), 0u)
      << hex;
  }
  EXPECT_EQ(ErrorOf("0x1 1 1 0 0 0\n").rfind("m.txt:1: expected", 0), 0u);
  EXPECT_EQ(ErrorOf("cut 0x1 0 0 1 0 0 0 1 0 1 1 0\n").rfind("m.txt:1: expected \"cut ", 0), 0u);
}

TEST(MoveList, InfAndNanAreNotFinite)
{
  for (const char* bad : { "nan", "-inf", "inf", "infinity", "NAN", "1e999" })
  {
    const std::string line = std::string("2 1 1 2.1 1 ") + bad;
    EXPECT_EQ(ErrorOf("2 1 1 2.1 1 1\n" + line + "\n"),
      "m.txt:2: the target is not finite: \"" + line + "\"")
      << bad;
  }
}

TEST(MoveList, ALongLineIsRefusedButALongCommentIsNot)
{
  const std::string padding(5000, ' ');
  EXPECT_EQ(
    ErrorOf("2 1 1 2.1 1 1" + padding + "\n").rfind("m.txt:1: the line is 5013 characters", 0), 0u);
  EXPECT_EQ(ErrorOf("# " + std::string(5000, 'x') + "\n"), "");
}

TEST(MoveList, ControlBytesAreEscapedInTheMessage)
{
  const std::string error = ErrorOf("1 1 1 0 0 \x1b[31m\n");
  EXPECT_EQ(error.find('\x1b'), std::string::npos) << error;
  EXPECT_NE(error.find("\\x1b"), std::string::npos) << error;
}

TEST(MoveList, CutLinesInterleaveWithMoves)
{
  vtkNew<vtkChainMailMoveList> list;
  ASSERT_TRUE(list->Parse("1 1 1 0 0 0\n"
                          "cut 0 0 0  1 0 0  0 1 0  1 1 0\n"
                          "  cut\t-1.5 2 3 4 5 6 7 8 9 10 11 12e1\r\n"
                          "2 2 2 1 1 1\n",
    "c.txt"))
    << list->GetLastError();
  ASSERT_EQ(list->GetNumberOfEntries(), 4);
  EXPECT_EQ(list->GetNumberOfEntries(vtkChainMailMoveList::MOVE), 2);
  EXPECT_EQ(list->GetNumberOfEntries(vtkChainMailMoveList::CUT), 2);
  EXPECT_EQ(list->GetEntry(0).Kind, vtkChainMailMoveList::MOVE);
  EXPECT_EQ(list->GetEntry(1).Kind, vtkChainMailMoveList::CUT);
  EXPECT_EQ(list->GetEntry(1).Line, 2);
  const double expected[12] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0 };
  for (int n = 0; n < 12; ++n)
  {
    EXPECT_EQ(list->GetEntry(1).Blade[n], expected[n]) << n;
  }
  EXPECT_EQ(list->GetEntry(2).Blade[0], -1.5);
  EXPECT_EQ(list->GetEntry(2).Blade[11], 120.0);
  EXPECT_EQ(list->GetEntry(3).Kind, vtkChainMailMoveList::MOVE);
  EXPECT_EQ(list->GetEntry(3).Line, 4);
}

TEST(MoveList, MalformedCutsNameTheLine)
{
  const std::string expected = "expected \"cut ax ay az bx by bz cx cy cz dx dy dz\", got ";
  EXPECT_EQ(ErrorOf("1 1 1 0 0 0\ncut 0 0 0 1 0 0 0 1 0 1 1\n"),
    "m.txt:2: " + expected + "\"cut 0 0 0 1 0 0 0 1 0 1 1\"");
  EXPECT_EQ(ErrorOf("cut 0 0 0 1 0 0 0 1 0 1 1 0 9\n").rfind("m.txt:1: " + expected, 0), 0u);
  EXPECT_EQ(ErrorOf("cut 0 0 0 1 0 0 0 1 0 1 one 0\n").rfind("m.txt:1: " + expected, 0), 0u);
  EXPECT_EQ(ErrorOf("cut\n").rfind("m.txt:1: " + expected, 0), 0u);
  // The keyword is lower case and a field of its own.
  EXPECT_EQ(ErrorOf("CUT 0 0 0 1 0 0 0 1 0 1 1 0\n").rfind("m.txt:1: expected \"i j k", 0), 0u);
  EXPECT_EQ(ErrorOf("cut0 0 0 1 0 0 0 1 0 1 1 0\n").rfind("m.txt:1: expected \"i j k", 0), 0u);
  EXPECT_EQ(ErrorOf("cut 0 0 0 1 0 0 0 1 0 1 1 nan\n"),
    "m.txt:1: the blade is not finite: \"cut 0 0 0 1 0 0 0 1 0 1 1 nan\"");
}

TEST(MoveList, AFailedParseKeepsTheList)
{
  vtkNew<vtkChainMailMoveList> moves;
  ASSERT_TRUE(moves->Parse("1 1 1 0 0 0\n", "good.txt"));
  EXPECT_FALSE(moves->Parse("1 1 1 0 0 0\n1 1 x 0 0 0\n", "bad.txt"));
  EXPECT_EQ(moves->GetLastError().rfind("bad.txt:2: ", 0), 0u) << moves->GetLastError();
  EXPECT_EQ(moves->GetLastErrorLine(), 2);
  EXPECT_EQ(moves->GetNumberOfEntries(), 1);
  EXPECT_EQ(moves->GetSourceName(), "good.txt");
  ASSERT_TRUE(moves->Parse("2 2 2 0 0 0\n", "next.txt"));
  EXPECT_EQ(moves->GetLastErrorLine(), 0);
  EXPECT_EQ(moves->GetEntry(0).Index[0], 2);
}

TEST(MoveList, ReadFileNamesTheFileProblem)
{
  const std::string dir = TempDir("read");
  vtkNew<vtkChainMailMoveList> moves;
  EXPECT_FALSE(moves->ReadFile(dir + "/nope.txt"));
  EXPECT_EQ(moves->GetLastError(), "moves file \"" + dir + "/nope.txt\" does not exist");
  EXPECT_FALSE(moves->ReadFile(dir));
  EXPECT_EQ(moves->GetLastError(), "moves file \"" + dir + "\" is a directory, not a file");
  EXPECT_FALSE(moves->ReadFile(""));
  EXPECT_EQ(moves->GetLastError(), "no moves file given");
  {
    std::ofstream(dir + "/bad.txt", std::ios::binary) << "1 1 1 0 0 0\r\n1 1 1 0 0\r\n";
  }
  EXPECT_FALSE(moves->ReadFile(dir + "/bad.txt"));
  EXPECT_EQ(moves->GetLastError(), dir + "/bad.txt:2: expected \"i j k x y z\", got \"1 1 1 0 0\"");
  std::filesystem::remove_all(dir);
}

TEST(MoveList, WriteReadRoundTrip)
{
  const std::string dir = TempDir("roundtrip");
  vtkNew<vtkChainMailMoveList> moves;
  moves->AddMove(1, 2, 3, 0.1, 1.0 / 3.0, -2e-7);
  const double blade[12] = { 0.1, 0.2, 0.3, 1, 0, 0, 0, 1.0 / 7.0, 0, 1, 1, -1e300 };
  moves->AddCut(blade);
  ASSERT_TRUE(moves->WriteFile(dir + "/m.txt")) << moves->GetLastError();
  vtkNew<vtkChainMailMoveList> back;
  ASSERT_TRUE(back->ReadFile(dir + "/m.txt")) << back->GetLastError();
  ASSERT_EQ(back->GetNumberOfEntries(), 2);
  EXPECT_EQ(back->GetEntry(0).Target[1], 1.0 / 3.0);
  EXPECT_EQ(back->GetEntry(0).Target[2], -2e-7);
  EXPECT_EQ(back->GetEntry(0).Line, 1);
  ASSERT_EQ(back->GetEntry(1).Kind, vtkChainMailMoveList::CUT);
  for (int n = 0; n < 12; ++n)
  {
    EXPECT_EQ(back->GetEntry(1).Blade[n], blade[n]) << n;
  }
  // Into a folder that does not exist: refused, named.
  EXPECT_FALSE(moves->WriteFile(dir + "/no/such/m.txt"));
  EXPECT_NE(moves->GetLastError().find("m.txt"), std::string::npos) << moves->GetLastError();
  std::filesystem::remove_all(dir);
}
