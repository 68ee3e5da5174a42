#include "VoxelDigest.h"

#include <openssl/evp.h>

#include <memory>
#include <stdexcept>

namespace neuroglow
{

std::string VoxelSha256(const Volume& volume)
{
  static_assert(sizeof(float) == 4, "float32 voxels");
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> context(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  const auto& data = volume.Data(); // x86-64 and aarch64 are little-endian: bytes as stored
  if (!context || EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr) != 1 ||
    EVP_DigestUpdate(context.get(), data.data(), data.size() * sizeof(float)) != 1 ||
    EVP_DigestFinal_ex(context.get(), digest, &length) != 1)
  {
    throw std::runtime_error("OpenSSL SHA-256 failed");
  }
  static const char* hex = "0123456789abcdef";
  std::string text;
  for (unsigned int n = 0; n < length; ++n)
  {
    text += hex[digest[n] >> 4];
    text += hex[digest[n] & 15];
  }
  return text;
}

} // namespace neuroglow
