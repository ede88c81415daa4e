// libFuzzer: the CLI's number lists and options (--compression/--stretch/--shear, --walls,
// --sphere, --plane, --relax). The first byte picks the parser; what it accepts must obey its
// documented range.
#include "chainmailParse.h"

#include <cmath>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size)
{
  if (size == 0)
  {
    return 0;
  }
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  auto check = [](bool ok)
  {
    if (!ok)
    {
      std::abort();
    }
  };
  try
  {
    switch (data[0] % 6)
    {
      case 0:
      case 1:
      case 2:
      {
        const auto kind = static_cast<chainmail::LimitKind>(data[0] % 3);
        double v[3];
        chainmail::ParseLimit("--limit", text, kind, v);
        for (double x : v)
        {
          check(std::isfinite(x));
          check(kind != chainmail::LimitKind::Compression || (x > 0 && x <= 1));
          check(kind != chainmail::LimitKind::Stretch || x >= 1);
          check(kind != chainmail::LimitKind::Shear || x >= 0);
        }
        break;
      }
      case 3:
      {
        double b[6];
        chainmail::ParseWalls(text, b);
        for (int a = 0; a < 3; ++a)
        {
          check(b[2 * a] <= b[2 * a + 1]);
        }
        break;
      }
      case 4:
      {
        const chainmail::Sphere s = chainmail::ParseSphere(text);
        check(s.Radius > 0 && std::isfinite(s.Radius));
        const chainmail::Plane p = chainmail::ParsePlane(text);
        const double len = std::sqrt(
          p.Normal[0] * p.Normal[0] + p.Normal[1] * p.Normal[1] + p.Normal[2] * p.Normal[2]);
        check(std::fabs(len - 1.0) < 1e-9);
        break;
      }
      default:
        check(chainmail::ParseSweeps("--relax", text) >= 0);
    }
  }
  catch (const chainmail::Failure&)
  {
  }
  return 0;
}
