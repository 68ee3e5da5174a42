#pragma once
// The Siemens CSA image header, the private element (0029,xx10) "SIEMENS CSA HEADER" of a
// mosaic, which says how many slices the mosaic holds and along which normal they are
// stacked. Our own reader, because GDCM's (gdcm::CSAHeader) asserts on a malformed header
// and so aborts the whole process, and allocates whatever length a header claims (both found
// by fuzzing). The SV10 layout and the older one without a signature: a count of elements,
// each a 64-byte name, VM, VR, SyngoDT, a count of items, each item a length and that many
// bytes padded to 4. Every count and length is checked against the bytes first.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace neuroglow
{

/// Element name -> its items' text (up to the first NUL, without the padding spaces; empty
/// items left out).
using CsaElements = std::map<std::string, std::vector<std::string>>;

/// Reads a CSA header. Throws InputError naming `what` when it is not one or is malformed
/// (a count or length beyond its bytes).
CsaElements ReadSiemensCsaHeader(const unsigned char* bytes, std::size_t size, const std::string& what);

} // namespace neuroglow
