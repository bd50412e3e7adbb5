#include "sha256.hpp"

#include <openssl/evp.h>

namespace dem2d {

// One-shot EVP digest (OpenSSL's libcrypto, Debian libssl-dev).
std::string sha256_hex(const std::string& data) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_Digest(data.data(), data.size(), md, &n, EVP_sha256(), nullptr);
  static const char hex[] = "0123456789abcdef";
  std::string s;
  for (unsigned int k = 0; k < n; ++k) s += {hex[md[k] >> 4], hex[md[k] & 15]};
  return s;
}

}  // namespace dem2d
