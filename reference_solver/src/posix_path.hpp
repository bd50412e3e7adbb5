// The few pathlib.PurePosixPath behaviours the messages depend on (str(), parent, /).
#pragma once
#include <string>

namespace dem2d {

std::string path_str(const std::string& p);     // str(Path(p)): "./a//b/" -> "a/b"
std::string path_parent(const std::string& p);  // str(Path(p).parent)
std::string path_join(const std::string& a, const std::string& b);  // str(Path(a) / b)

}  // namespace dem2d
