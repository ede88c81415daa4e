// The chainmail tool's command line: its three subcommands as typed CLI11 options.
//
// Every option value the command line alone can judge (limits, sweep counts, walls, obstacles,
// stride, crop, the output's name) is parsed while CLI11 parses, by the rules and messages of
// chainmailParse.h: a bad one is a usage error (exit 2), found before any file is read.
// Options that contradict each other are CLI11 `needs` / `excludes` relations.

#ifndef chainmailOptions_h
#define chainmailOptions_h

#include "chainmailParse.h"
#include "chainmailScan.h"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace chainmail
{
struct DeformOptions
{
  std::string Input;
  std::string Output;
  std::string Moves;
  double Compression[3] = { 0.8, 0.8, 0.8 };
  double Stretch[3] = { 1.2, 1.2, 1.2 };
  double Shear[3] = { 0.1, 0.1, 0.1 };
  std::string Pinned;
  bool UsePinned = false; // --pinned given, even as "" (which then names no array)
  std::string PinLabels;  // --pin-labels as given: labels whose tissues are anchored
  std::vector<int> PinLabelValues;
  bool UsePinLabels = false;
  std::string Labels;
  bool UseLabels = false;
  std::string Tissues;
  bool UseTissues = false;
  int RelaxSweeps = 0;
  int ReleaseSweeps = 0;
  bool UseWalls = false;
  double Walls[6] = { 0, 0, 0, 0, 0, 0 };
  std::string WallsText; // as given, for messages
  std::vector<Sphere> Spheres;
  std::vector<std::string> SphereTexts;
  std::vector<Plane> Planes;
  std::vector<std::string> PlaneTexts;
  bool Stats = false;
  // Scan inputs only.
  std::string Series;
  std::string Stride;
  std::string Crop;
  bool ResampleLabels = false;
  std::string DeformedImage;
};

// The subcommands the tool has, filled by Parse().
struct CommandLine
{
  DeformOptions Deform;
  InfoOptions Info;
  SegmentOptions Segment;
  bool IsInfo = false;
  bool IsSegment = false;
};

/**
 * Parse argv into `line`. Returns -1 when the tool should go on, else the exit status: 0
 * after --help, 2 after a usage error (one "chainmail: ..." line on stderr).
 */
int Parse(int argc, char** argv, CommandLine& line);
}

#endif
