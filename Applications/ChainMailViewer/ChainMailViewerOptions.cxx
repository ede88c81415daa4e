#include "ChainMailViewerOptions.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <sstream>

const char* ChainMailViewerOptions::Usage()
{
  return "Usage: ChainMailViewer [SCAN] [-s|--labels LABELS] [-l|--tissues TABLE.json|LABELS.txt]\n"
         "                       [--stride s] [--session FILE] [--play MOVES.txt]\n"
         "                       [--screenshot OUT.png] [--quit] [--size WxH]\n"
         "                       [--panel NAME] [--color NAME]\n"
         "\n"
         "  SCAN, -g SCAN        scan to open: NRRD, MetaImage, NIfTI or a DICOM folder\n"
         "  -s, --labels LABELS  label map on the scan's grid\n"
         "  -l, --tissues TABLE  tissue table: ChainMail JSON or an ITK-SNAP label file\n"
         "  --stride s           keep every s-th voxel along each axis when building\n"
         "  --session FILE       open a saved session\n"
         "  --play MOVES.txt     play a MOVES file (moves and cut lines) after building\n"
         "  --screenshot OUT.png save a picture of the window once everything is done\n"
         "  --quit               exit when done; errors go to stderr and the exit code is 1\n"
         "  --size WxH           fixed window size (documentation pictures, tests)\n"
         "  --panel NAME         panel to show: data, segment, tissues, build, deform\n"
         "  --color NAME         3D colouring: tissue, intensity, displacement, solid\n"
         "\n"
         "With no SCAN and no --session the shipped default dataset opens (the MR head of\n"
         "insighttoolkit5-examples with its k-means labels), built and ready to drag.\n";
}

bool ChainMailViewerOptions::Parse(const std::vector<std::string>& args, std::string& error)
{
  auto value = [&](size_t& i, std::string& out) -> bool
  {
    const std::string& name = args[i];
    if (i + 1 >= args.size())
    {
      error = name + " needs a value";
      return false;
    }
    out = args[++i];
    return true;
  };
  for (size_t i = 0; i < args.size(); ++i)
  {
    const std::string& a = args[i];
    std::string text;
    if (a == "-h" || a == "--help")
    {
      this->Help = true;
    }
    else if (a == "-g" || a == "--grey")
    {
      if (!value(i, this->Scan))
      {
        return false;
      }
    }
    else if (a == "-s" || a == "--labels" || a == "--segmentation")
    {
      if (!value(i, this->Labels))
      {
        return false;
      }
    }
    else if (a == "-l" || a == "--tissues")
    {
      if (!value(i, this->Tissues))
      {
        return false;
      }
    }
    else if (a == "--session")
    {
      if (!value(i, this->Session))
      {
        return false;
      }
    }
    else if (a == "--play")
    {
      if (!value(i, this->Play))
      {
        return false;
      }
    }
    else if (a == "--screenshot")
    {
      if (!value(i, this->Screenshot))
      {
        return false;
      }
      // The picture is a PNG whatever the name says: a name that says otherwise is refused.
      const std::string& n = this->Screenshot;
      std::string ext = n.size() >= 4 ? n.substr(n.size() - 4) : std::string();
      std::transform(
        ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (ext != ".png")
      {
        error = "--screenshot \"" + n + "\" must end in .png: the viewer writes a PNG image";
        return false;
      }
    }
    else if (a == "--stride")
    {
      if (!value(i, text))
      {
        return false;
      }
      char* end = nullptr;
      long s = std::strtol(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || s < 1 || s > 64)
      {
        error = "--stride needs an integer from 1 to 64, got \"" + text + "\"";
        return false;
      }
      this->Stride = static_cast<int>(s);
    }
    else if (a == "--size")
    {
      if (!value(i, text))
      {
        return false;
      }
      std::istringstream in(text);
      char x = 0;
      int w = 0, h = 0;
      if (!(in >> w >> x >> h) || x != 'x' || w < 200 || h < 150 || w > 8192 || h > 8192)
      {
        error = "--size needs WIDTHxHEIGHT (at least 200x150), got \"" + text + "\"";
        return false;
      }
      this->Width = w;
      this->Height = h;
    }
    else if (a == "--panel" || a == "--color")
    {
      if (!value(i, text))
      {
        return false;
      }
      const bool panel = a == "--panel";
      const std::vector<std::string> names = panel
        ? std::vector<std::string>{ "data", "segment", "tissues", "build", "deform" }
        : std::vector<std::string>{ "tissue", "intensity", "displacement", "solid" };
      if (std::find(names.begin(), names.end(), text) == names.end())
      {
        error = a + " does not know \"" + text + "\"";
        return false;
      }
      (panel ? this->Panel : this->Color) = text;
    }
    else if (a == "--quit")
    {
      this->Quit = true;
    }
    else if (!a.empty() && a[0] == '-' && a != "-")
    {
      error = "unknown option " + a;
      return false;
    }
    else if (this->Scan.empty())
    {
      this->Scan = a;
    }
    else
    {
      error = "more than one scan named: \"" + this->Scan + "\" and \"" + a + "\"";
      return false;
    }
  }
  if (!this->Labels.empty() && this->Scan.empty())
  {
    // Pairing them with the default head (or a session's scan) would be a silent guess.
    error = "the label map \"" + this->Labels + "\" needs its scan: name the scan too (-g SCAN)";
    return false;
  }
  return true;
}
