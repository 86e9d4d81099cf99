#pragma once

#include <cstdint>
#include <vector>

namespace flotilla::dds {

// Points an idlc-generated sequence (any dds_sequence_*: _maximum, _length, _buffer,
// _release) at a vector's elements without copying; the vector must outlive the sample.
// dds_write serialises before returning, so a written sample needs nothing after that.
template <typename T, typename Seq>
void BorrowSequence(const std::vector<T>& v, Seq* s) {
  s->_maximum = s->_length = static_cast<uint32_t>(v.size());
  s->_buffer = const_cast<T*>(v.data());
  s->_release = false;
}

}  // namespace flotilla::dds
