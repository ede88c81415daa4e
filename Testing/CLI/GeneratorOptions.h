// The command line of the data generators (make_block, make_phantom): one OUTPUT, --help.
// CLI11 parses it, so "--help" prints the usage instead of naming the file to write.
#ifndef GeneratorOptions_h
#define GeneratorOptions_h

#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

namespace chainmail
{
// False when the program must exit with `status`: 0 after --help, 2 for a usage error (one
// "NAME: ..." line on stderr).
inline bool ParseGeneratorOutput(
  int argc, char** argv, const char* name, const char* what, std::string& output, int& status)
{
  CLI::App app(what, name);
  app.add_option("OUTPUT", output, "the .vts file to write")->required();
  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::CallForHelp&)
  {
    std::fputs(app.help().c_str(), stdout);
    status = 0;
    return false;
  }
  catch (const CLI::ParseError& e)
  {
    std::fprintf(stderr, "%s: %s (see --help)\n", name, e.what());
    status = 2;
    return false;
  }
  return true;
}
}

#endif
