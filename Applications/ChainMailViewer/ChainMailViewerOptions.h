// The viewer's command line:
//   ChainMailViewer [SCAN] [-s|--labels LABELS] [-l|--tissues TABLE.json|LABELS.txt]
//                   [--stride s] [--session FILE] [--play MOVES.txt]
//                   [--screenshot OUT.png] [--quit]
// -g SCAN is accepted as in ITK-SNAP. No Qt here, so the parser is tested without a display.
#ifndef ChainMailViewerOptions_h
#define ChainMailViewerOptions_h

#include <string>
#include <vector>

struct ChainMailViewerOptions
{
  std::string Scan;
  std::string Labels;
  std::string Tissues;
  std::string Session;
  std::string Play;
  std::string Screenshot;
  int Stride = 0; // 0: the session's default (a target element count)
  bool Quit = false;
  bool Help = false;
  // Render at a fixed window size (tests, documentation pictures): --size WxH.
  int Width = 0;
  int Height = 0;
  // Documentation pictures: the panel shown (data, segment, tissues, build, deform) and the
  // 3D view's colouring (tissue, intensity, displacement, solid).
  std::string Panel;
  std::string Color;

  bool Scripted() const { return this->Quit; }
  // Whether to open the shipped default dataset (nothing to open was named).
  bool OpenDefault() const { return this->Scan.empty() && this->Session.empty(); }

  // Parse argv[1..]; false with a message naming the problem (a usage error).
  bool Parse(const std::vector<std::string>& args, std::string& error);
  static const char* Usage();
};

#endif
