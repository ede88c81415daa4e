#include "chainmailOptions.h"

#include "chainmailPins.h"

#include <cstdio>
#include <functional>

namespace chainmail
{
namespace
{
// A value parser run by CLI11 on every value of an option, in the order given: CLI11 catches
// only its own ValidationError (whose text it prefixes with the option name), so the parsers'
// Failure passes through with its message whole and Parse() makes it a usage error.
//
// Every value first passes CheckValue (an option's own parser would otherwise judge "" or a
// swallowed option by its own rules, or not at all).
void CheckValue(const std::string& option, const std::string& text)
{
  if (text.empty())
  {
    throw Failure(option + ": empty value");
  }
  // CLI11 hands an option that needs a value the next argument even when it is an option
  // ("--moves --stats m"); a file really named "--x" can be given as ./--x.
  if (text.compare(0, 2, "--") == 0)
  {
    throw Failure(option + ": missing value (got option " + text + ")");
  }
}

CLI::Option* Each(CLI::Option* option, std::function<void(const std::string&)> parse)
{
  const std::string name = option->get_name();
  return option->each(
    [name, parse](const std::string& text)
    {
      CheckValue(name, text);
      parse(text);
    });
}

// CheckValue on every value of every option of `command` that takes one (flags take none).
void CheckEveryValue(CLI::App* command)
{
  for (CLI::Option* option : command->get_options())
  {
    if (option->get_type_size() != 0)
    {
      const std::string name = option->get_name();
      option->each([name](const std::string& text) { CheckValue(name, text); });
    }
  }
}

// CLI11 reads "-o=x" as the value "=x" (only long options take "="): refuse such a name rather
// than write a file called "=x". A file that really starts with '=' can be given as ./=x.
void CheckOutputName(const std::string& option, const std::string& text)
{
  if (!text.empty() && text[0] == '=')
  {
    throw Failure(option + " " + Quote(text) +
      ": an output name does not start with '=': write -o NAME or --output=NAME (a file really "
      "named so: ./" +
      text + ")");
  }
}

// Options that contradict each other: CLI11 checks them (needs / excludes, shown in --help);
// the message says why.
struct Relation
{
  CLI::Option* Option;
  CLI::Option* Other;
  bool Needs; // else excludes
  std::string Message;
  bool Broken() const
  {
    return this->Option->count() > 0 && (this->Other->count() > 0) != this->Needs;
  }
};

void Relate(std::vector<Relation>& relations, CLI::Option* option, CLI::Option* other, bool needs,
  const std::string& message)
{
  if (needs)
  {
    option->needs(other);
  }
  else
  {
    option->excludes(other);
  }
  relations.push_back(Relation{ option, other, needs, message });
}

const char* const InputHelp =
  "Input grid: .vts structured grid, or .vti image (one element per voxel)";
const char* const ScanHelp =
  "Scan: .nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz, or a directory of DICOM files";

std::vector<CLI::Option*> AddLimits(CLI::App* deform, DeformOptions& opt)
{
  struct Limit
  {
    const char* Name;
    LimitKind Kind;
    double* Values;
    const char* Default;
    const char* Help;
    const char* Type;
  };
  const Limit limits[] = {
    { "--compression", LimitKind::Compression, opt.Compression, "0.8",
      "Compression limit in (0, 1]: one value, or three for lattice axes i,j,k", "C" },
    { "--stretch", LimitKind::Stretch, opt.Stretch, "1.2",
      "Stretch limit >= 1: one value, or three for lattice axes i,j,k", "S" },
    { "--shear", LimitKind::Shear, opt.Shear, "0.1",
      "Shear limit >= 0: one value, or three for lattice axes i,j,k", "H" },
  };
  std::vector<CLI::Option*> options;
  for (const Limit& l : limits)
  {
    CLI::Option* option = Each(deform->add_option(l.Name, l.Help),
      [l](const std::string& text) { ParseLimit(l.Name, text, l.Kind, l.Values); });
    options.push_back(option->default_str(l.Default)->type_name(l.Type));
  }
  return options;
}

// A repeatable obstacle option: each occurrence parsed into `values`, its text kept in `texts`
// for messages. One value per occurrence (not CLI11's greedy vector default), so that a
// repeated flag adds an obstacle and never swallows INPUT.
template <typename T>
void AddObstacles(CLI::App* deform, const char* name, const char* help, const char* type,
  std::vector<T>& values, std::vector<std::string>& texts, T (*parse)(const std::string&))
{
  const std::string description = help; // a const string: CLI11's description overload
  Each(deform->add_option(name, description),
    [&values, &texts, parse](const std::string& text)
    {
      values.push_back(parse(text));
      texts.push_back(text);
    })
    ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
    ->allow_extra_args(false)
    ->type_name(type);
}

void AddConstraints(CLI::App* deform, DeformOptions& opt)
{
  Each(deform->add_option(
         "--relax", "Relaxation sweeps after every move, the grabbed element held at its target"),
    [&opt](const std::string& text) { opt.RelaxSweeps = ParseSweeps("--relax", text); })
    ->default_str("0")
    ->type_name("N");
  Each(deform->add_option("--release-relax",
         "After the last move, release the grabbed element and relax up to N sweeps"),
    [&opt](const std::string& text) { opt.ReleaseSweeps = ParseSweeps("--release-relax", text); })
    ->default_str("0")
    ->type_name("N");
  Each(deform->add_option("--walls",
         "Axis-aligned box (world units) that every element stays inside; min <= max per axis"),
    [&opt](const std::string& text)
    {
      ParseWalls(text, opt.Walls);
      opt.WallsText = text;
      opt.UseWalls = true;
    })
    ->type_name("xmin,xmax,ymin,ymax,zmin,zmax");
  AddObstacles(deform, "--sphere",
    "Spherical obstacle (center, radius > 0): every element stays outside the ball. "
    "Repeat the flag for more spheres",
    "cx,cy,cz,r", opt.Spheres, opt.SphereTexts, ParseSphere);
  AddObstacles(deform, "--plane",
    "Plane obstacle through (ox,oy,oz) with normal (nx,ny,nz), any non-zero length: every "
    "element stays on the side the normal points to. Repeat the flag for more planes",
    "ox,oy,oz,nx,ny,nz", opt.Planes, opt.PlaneTexts, ParsePlane);
}

void AddScanOptions(CLI::App* deform, DeformOptions& opt)
{
  deform
    ->add_option("--series", opt.Series,
      "Scan input that is a DICOM directory of several series: the series, by index (as "
      "'chainmail info' lists them) or by UID (or a unique prefix of one)")
    ->type_name("INDEX|UID");
  Each(deform->add_option("--stride", opt.Stride,
         "Scan input: keep every s-th voxel (0, s, 2s, ...), one value or one per axis; MOVES "
         "indices refer to the kept voxels"),
    CheckStride)
    ->type_name("s|si,sj,sk");
  Each(deform->add_option("--crop", opt.Crop,
         "Scan input: build the grid from the voxels i0..i1, j0..j1, k0..k1 (inclusive, voxel "
         "indices of the scan) only, or from the bounding box of the non-zero labels ('labels')"),
    CheckCrop)
    ->type_name("i0,i1,j0,j1,k0,k1|labels");
  Each(deform->add_option("--deformed-image", opt.DeformedImage,
         "Scan input: also write the scan resampled through the deformation (same geometry and "
         "voxel type; voxels the object left take the scan's minimum), format by extension"),
    [](const std::string& text) { CheckOutputName("--deformed-image", text); })
    ->type_name("IMAGE");
  deform->add_flag("--resample-labels", opt.ResampleLabels,
    "Scan input: resample a label map of another geometry onto the scan (nearest neighbour) "
    "instead of failing");
}

CLI::App* AddDeform(CLI::App& app, DeformOptions& opt, std::vector<Relation>& relations)
{
  CLI::App* deform = app.add_subcommand("deform", "Deform a grid by a list of moves");
  deform->footer(
    "Applies the moves of MOVES.txt, in order, to the grid INPUT and writes the deformed grid "
    "(input point data plus a \"Displacement\" vector array; once cut lines sever links, also "
    "\"SeveredLinks\", a per-element bit mask of the cut links, and \"ComponentId\", the "
    "piece of each element) to OUTPUT.vts.\n"
    "Relaxation (--relax, --release-relax) stops early once a sweep moves no element further "
    "than 1e-6 of the smallest rest length (the mean spacing along a lattice axis). Obstacles "
    "and walls that already contain part of the input are an error.\n"
    "Exit status: 0 success, 1 bad input (one \"chainmail: \" line on stderr), 2 usage error "
    "(a missing, unknown or contradictory option, or a bad option value).");
  deform->add_option("INPUT", opt.Input, InputHelp)->required()->type_name("FILE");
  Each(deform->add_option("-o,--output", opt.Output, "Output structured grid (.vts)"),
    [](const std::string& text) { CheckOutputName("-o", text); })
    ->required()
    ->type_name("OUTPUT.vts");
  deform
    ->add_option("--moves", opt.Moves,
      "Moves, one \"i j k x y z\" per line: grab lattice element (i, j, k), 0-based, and "
      "move it toward world position (x, y, z); or \"cut ax ay az bx by bz cx cy cz dx dy dz\": "
      "sweep the blade from segment (a, b) to segment (c, d) and sever the links it crosses; "
      "moves and cuts apply in file order; '#' lines are comments")
    ->required()
    ->type_name("MOVES.txt");
  const std::vector<CLI::Option*> limits = AddLimits(deform, opt);
  CLI::Option* pinned =
    deform
      ->add_option("--pinned", opt.Pinned,
        "Integer point-data array of INPUT; elements where it is non-zero never move. For a "
        "scan input, an integer image on the scan's geometry (non-zero = pinned)")
      ->type_name("ARRAYNAME|IMAGE");
  CLI::Option* labels =
    deform
      ->add_option("--labels", opt.Labels,
        "Integer point-data array of INPUT with tissue labels; label 0 is not part of the "
        "object (non-convex objects). Without --tissues the limits above apply everywhere")
      ->type_name("ARRAYNAME");
  CLI::Option* tissues =
    deform
      ->add_option("--tissues", opt.Tissues,
        "Tissue table (JSON, see Data/README.md): limits, elastic range and relaxation rate per "
        "label of --labels; replaces --compression/--stretch/--shear")
      ->type_name("TABLE.json");
  Relate(relations, tissues, labels, true,
    "--tissues needs --labels (the point-data array of tissue labels)");
  for (CLI::Option* limit : limits)
  {
    Relate(relations, tissues, limit, false,
      "the tissue table sets the limits; drop --compression/--stretch/--shear");
  }
  CLI::Option* pinLabels = Each(
    deform->add_option("--pin-labels", opt.PinLabels,
      "Anchor these labels of --labels (comma-separated): their elements never move, with "
      "the --pinned ones (the tissue table's \"anchored\"; each label must be present and, "
      "with --tissues, in the table)"),
    [&opt](const std::string& text) {
      opt.PinLabelValues = ParsePinLabels(text);
    })->type_name("L1,L2,...");
  Relate(relations, pinLabels, labels, true,
    "--pin-labels needs --labels (the tissue labels to anchor)");
  AddConstraints(deform, opt);
  AddScanOptions(deform, opt);
  deform->add_flag("--stats", opt.Stats,
    "Print \"moves=N moved=M total_ms=T mean_ms=A max_ms=B\" to stdout (deformation time of "
    "the moves); with cut lines, \" cuts=C severed=S cut_ms=T\" follows (the blade's cuts, the "
    "links they severed, their time); when a tissue has tear_stretch, \" torn=N\" (the links "
    "moves tore); with relaxation, \" relax_ms=R energy=E\" follows (time spent relaxing, elastic "
    "energy at the end); for a scan input, \" build_ms=B\" follows (reading the scan and "
    "building its grid); \" pinned=P\" ends it: the elements pinned (--pinned, --pin-labels and "
    "the table's anchored tissues)");
  CheckEveryValue(deform);
  // After every check: what was given.
  deform->callback(
    [&opt, pinned, labels, tissues, pinLabels]()
    {
      if (opt.Crop == "labels" && labels->count() == 0)
      {
        throw Failure("--crop labels needs --labels (the label map whose bounding box to crop to)");
      }
      opt.UsePinned = pinned->count() > 0;
      opt.UseLabels = labels->count() > 0;
      opt.UseTissues = tissues->count() > 0;
      opt.UsePinLabels = pinLabels->count() > 0;
    });
  return deform;
}

CLI::App* AddInfo(CLI::App& app, InfoOptions& info)
{
  CLI::App* command = app.add_subcommand("info", "Describe a scan (and its label map)");
  command->footer("Prints dimensions, spacing, origin, direction, voxel type and value range; "
                  "with --labels, whether the label map has the scan's geometry and the "
                  "voxel count of every label. A DICOM directory lists its series first.");
  command->add_option("SCAN", info.Scan, ScanHelp)->required()->type_name("SCAN");
  CLI::Option* labels =
    command->add_option("--labels", info.Labels, "Label map file")->type_name("LABELS");
  command->add_option("--series", info.Series, "DICOM series, by index or UID")
    ->type_name("INDEX|UID");
  CheckEveryValue(command);
  command->callback([&info, labels]() { info.UseLabels = labels->count() > 0; });
  return command;
}

CLI::App* AddSegment(CLI::App& app, SegmentOptions& seg)
{
  CLI::App* segment = app.add_subcommand("segment", "Segment a scan into a label map");
  segment->footer("Exactly one method. --threshold rules give lo <= value < hi the label; later "
                  "rules win. --ct-preset (Hounsfield units): air < -400 stays 0, fat "
                  "[-400, -30) is 1, soft tissue [-30, 300) is 2, bone >= 300 is 3. --otsu N: N "
                  "Otsu thresholds, labels 0 (darkest) to N. --seed grows the region of "
                  "lo <= value <= hi connected to voxel (i, j, k) as label 1; --seed-confidence "
                  "grows it by the region's mean +- multiplier x standard deviation. The output "
                  "format follows its extension. A segmentation that labels no voxel is an "
                  "error (exit 1, nothing written): deform would refuse its label map.");
  segment->add_option("SCAN", seg.Scan, ScanHelp)->required()->type_name("SCAN");
  Each(segment->add_option(
         "-o,--output", seg.Output, "Label map (.nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz)"),
    [](const std::string& text) { CheckOutputName("-o", text); })
    ->required()
    ->type_name("LABELS");
  segment
    ->add_option("--threshold", seg.Thresholds, "Rule: lo <= value < hi gets label (repeatable)")
    ->allow_extra_args(false)
    ->type_name("lo,hi,label");
  segment->add_flag("--ct-preset", seg.CTPreset, "Hounsfield presets: air, fat, soft tissue, bone");
  segment->add_option("--otsu", seg.Otsu, "Otsu's method with N thresholds (MR)")->type_name("N");
  segment->add_option("--seed", seg.Seed, "Region growing by connected threshold")
    ->type_name("i,j,k,lo,hi");
  segment
    ->add_option("--seed-confidence", seg.SeedConfidence, "Region growing by confidence connected")
    ->type_name("i,j,k,multiplier");
  segment
    ->add_option("--smooth", seg.Smooth,
      "Gaussian smoothing before segmenting: standard deviation in the scan's units (mm)")
    ->type_name("SIGMA");
  segment->add_flag("--fill-holes", seg.FillHoles,
    "Fill background voxels enclosed by the object with the nearest label");
  segment->add_flag("--largest", seg.Largest, "Keep only the largest connected part of the object");
  segment->add_option("--series", seg.Series, "DICOM series, by index or UID")
    ->type_name("INDEX|UID");
  CheckEveryValue(segment);
  // The method and its values need no file: checked with the command line.
  segment->callback([&seg]() { seg.Method = ParseSegmentMethod(seg); });
  return segment;
}

// The one line of a usage error.
std::string UsageMessage(
  const CLI::ParseError& e, const std::vector<Relation>& relations, int argc, char** argv)
{
  if (dynamic_cast<const CLI::RequiresError*>(&e) || dynamic_cast<const CLI::ExcludesError*>(&e))
  {
    for (const Relation& r : relations)
    {
      if (r.Broken())
      {
        return r.Message;
      }
    }
  }
  // CLI11 reports a mistyped subcommand as a missing one; name it instead.
  const std::string first = argc > 1 ? argv[1] : "";
  const bool known = first == "deform" || first == "info" || first == "segment";
  if (argc > 1 && argv[1][0] != '-' && !known)
  {
    return "unknown subcommand " + Quote(argv[1]);
  }
  // An unknown option before the subcommand: CLI11 would report what the subcommand lacks.
  if (argc > 1 && argv[1][0] == '-' && first != "-h" && first != "--help" && first != "--version")
  {
    return "unknown option " + Quote(argv[1]);
  }
  return OneLine(e.what());
}

int Usage(const std::string& message)
{
  std::fprintf(stderr, "chainmail: %s (see 'chainmail --help')\n", message.c_str());
  return 2;
}
}

int Parse(int argc, char** argv, CommandLine& line)
{
  CLI::App app{ "3D ChainMail deformation of structured grids.", "chainmail" };
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("chainmail ") + CHAINMAIL_VERSION);
  std::vector<Relation> relations;
  AddDeform(app, line.Deform, relations);
  CLI::App* info = AddInfo(app, line.Info);
  CLI::App* segment = AddSegment(app, line.Segment);
  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::ParseError& e)
  {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success))
    {
      return app.exit(e); // --help
    }
    return Usage(UsageMessage(e, relations, argc, argv));
  }
  catch (const Failure& e) // a bad value, from the parsers of chainmailParse.h
  {
    return Usage(OneLine(e.what()));
  }
  line.IsInfo = info->parsed();
  line.IsSegment = segment->parsed();
  return -1;
}
}
