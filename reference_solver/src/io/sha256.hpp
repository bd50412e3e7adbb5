// SHA-256 of a byte string, as lowercase hex: run.json's scene_sha256.
#pragma once
#include <string>

namespace dem2d {
std::string sha256_hex(const std::string& data);
}
