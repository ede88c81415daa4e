#include "vtkChainMailRecentFiles.h"

#include "vtkObjectFactory.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

vtkStandardNewMacro(vtkChainMailRecentFiles);

vtkChainMailRecentFiles::vtkChainMailRecentFiles() = default;
vtkChainMailRecentFiles::~vtkChainMailRecentFiles() = default;

namespace
{
const char* const KindNames[] = { "scan", "labels", "tissues", "session" };
}

const char* vtkChainMailRecentFiles::GetKindName(int kind)
{
  return kind >= SCAN && kind <= SESSION ? KindNames[kind] : "scan";
}

std::string vtkChainMailRecentFiles::NormalizePath(const std::string& path)
{
  if (path.empty())
  {
    return path;
  }
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(std::filesystem::path(path), ec);
  if (ec)
  {
    p = std::filesystem::path(path);
  }
  std::string s = p.lexically_normal().string();
  // "dir/" and "dir" are one folder.
  while (s.size() > 1 && s.back() == '/')
  {
    s.pop_back();
  }
  return s;
}

void vtkChainMailRecentFiles::Add(const std::string& path, int kind)
{
  const std::string p = NormalizePath(path);
  if (p.empty())
  {
    return;
  }
  this->Entries.erase(std::remove_if(this->Entries.begin(), this->Entries.end(),
                        [&](const Entry& e) { return e.Path == p; }),
    this->Entries.end());
  Entry e;
  e.Path = p;
  e.Kind = kind >= SCAN && kind <= SESSION ? kind : SCAN;
  this->Entries.insert(this->Entries.begin(), e);
  if (static_cast<int>(this->Entries.size()) > this->MaximumNumberOfFiles)
  {
    this->Entries.resize(this->MaximumNumberOfFiles);
  }
  this->Modified();
}

bool vtkChainMailRecentFiles::Remove(const std::string& path)
{
  const std::string p = NormalizePath(path);
  const size_t before = this->Entries.size();
  this->Entries.erase(std::remove_if(this->Entries.begin(), this->Entries.end(),
                        [&](const Entry& e) { return e.Path == p; }),
    this->Entries.end());
  if (this->Entries.size() != before)
  {
    this->Modified();
    return true;
  }
  return false;
}

void vtkChainMailRecentFiles::Clear()
{
  if (!this->Entries.empty())
  {
    this->Entries.clear();
    this->Modified();
  }
}

int vtkChainMailRecentFiles::RemoveMissing()
{
  const size_t before = this->Entries.size();
  this->Entries.erase(std::remove_if(this->Entries.begin(), this->Entries.end(),
                        [](const Entry& e)
                        {
                          std::error_code ec;
                          return !std::filesystem::exists(e.Path, ec);
                        }),
    this->Entries.end());
  const int removed = static_cast<int>(before - this->Entries.size());
  if (removed)
  {
    this->Modified();
  }
  return removed;
}

void vtkChainMailRecentFiles::SetMaximumNumberOfFiles(int n)
{
  n = std::max(1, n);
  if (n == this->MaximumNumberOfFiles)
  {
    return;
  }
  this->MaximumNumberOfFiles = n;
  if (static_cast<int>(this->Entries.size()) > n)
  {
    this->Entries.resize(n);
  }
  this->Modified();
}

std::string vtkChainMailRecentFiles::ToText() const
{
  std::string text;
  for (const Entry& e : this->Entries)
  {
    text += GetKindName(e.Kind);
    text += '\t';
    text += e.Path;
    text += '\n';
  }
  return text;
}

void vtkChainMailRecentFiles::FromText(const std::string& text)
{
  std::vector<Entry> entries;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line) && static_cast<int>(entries.size()) < this->MaximumNumberOfFiles)
  {
    const size_t tab = line.find('\t');
    if (tab == std::string::npos || tab + 1 >= line.size())
    {
      continue;
    }
    const std::string kind = line.substr(0, tab);
    Entry e;
    e.Kind = -1;
    for (int k = SCAN; k <= SESSION; ++k)
    {
      if (kind == KindNames[k])
      {
        e.Kind = k;
      }
    }
    e.Path = NormalizePath(line.substr(tab + 1));
    if (e.Kind < 0 || e.Path.empty() ||
      std::any_of(entries.begin(), entries.end(), [&](const Entry& o) { return o.Path == e.Path; }))
    {
      continue;
    }
    entries.push_back(e);
  }
  this->Entries.swap(entries);
  this->Modified();
}

void vtkChainMailRecentFiles::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "MaximumNumberOfFiles: " << this->MaximumNumberOfFiles << "\n";
  for (const Entry& e : this->Entries)
  {
    os << indent << GetKindName(e.Kind) << ": " << e.Path << "\n";
  }
}
