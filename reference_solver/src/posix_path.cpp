#include "posix_path.hpp"

#include <vector>

namespace dem2d {

namespace {
struct Parts {
  std::string root;  // "", "/" or "//"
  std::vector<std::string> parts;
};

Parts split(const std::string& p) {
  Parts out;
  size_t k = 0;
  if (p.compare(0, 2, "//") == 0 && p.compare(0, 3, "///") != 0) {
    out.root = "//";
  } else if (!p.empty() && p[0] == '/') {
    out.root = "/";
  }
  while (k < p.size()) {
    size_t e = p.find('/', k);
    if (e == std::string::npos) e = p.size();
    std::string part = p.substr(k, e - k);
    if (!part.empty() && part != ".") out.parts.push_back(part);
    k = e + 1;
  }
  return out;
}

std::string join(const Parts& x) {
  std::string s = x.root;
  for (size_t k = 0; k < x.parts.size(); ++k) s += (k ? "/" : "") + x.parts[k];
  return s.empty() ? "." : s;
}
}  // namespace

std::string path_str(const std::string& p) { return join(split(p)); }

std::string path_parent(const std::string& p) {
  Parts x = split(p);
  if (!x.parts.empty()) x.parts.pop_back();
  return join(x);
}

std::string path_join(const std::string& a, const std::string& b) {
  Parts y = split(b);
  if (!y.root.empty()) return join(y);
  Parts x = split(a);
  for (auto& q : y.parts) x.parts.push_back(q);
  return join(x);
}

}  // namespace dem2d
