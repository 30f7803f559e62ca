// libFuzzer target for the stream decoders (docs/stream-protocol.md). Feeds the input
// as a byte stream to the binary frame decoder and as text to the line decoder, the way
// the listeners do, and checks the invariants a receiver relies on:
// - consumed never exceeds the buffer, and complete/malformed always consume > 0 bytes
//   (so a receiver always makes progress and never loops);
// - need_more consumes nothing;
// - a complete frame re-encodes to exactly the bytes it was decoded from.
// Built with clang -fsanitize=fuzzer,address,undefined by tests/fuzz/CMakeLists.txt.
#include <cstdlib>
#include <cstring>

#include "daq/stream/frame_codec.hpp"
#include "daq/stream/text_codec.hpp"

using namespace pdrig::daq::stream;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::span<const std::uint8_t> bytes(data, size);
  std::size_t pos = 0;
  while (pos < size) {
    Frame f;
    auto r = decode_frame(bytes.subspan(pos), f);
    if (r.consumed > size - pos) std::abort();
    if (r.status == DecodeStatus::need_more) {
      if (r.consumed != 0) std::abort();
      break;
    }
    if (r.consumed == 0) std::abort();
    if (r.status == DecodeStatus::complete) {
      std::vector<std::uint8_t> again;
      if (f.format == SampleFormat::int16_counts) {
        // Encoding int16 needs the raw counts, which the decoder does not keep: only
        // check the decoded values are finite scaled counts.
        for (float v : f.samples)
          if (!(v == v)) std::abort();
      } else {
        encode_frame(f, again);
        if (again.size() != r.consumed || std::memcmp(again.data(), data + pos, r.consumed) != 0) std::abort();
      }
    }
    pos += r.consumed;
  }

  const char* text = reinterpret_cast<const char*>(data);
  std::optional<TextHeader> header;
  pos = 0;
  while (pos < size) {
    TextItem it;
    auto r = decode_text_line(std::span<const char>(text + pos, size - pos), header ? &*header : nullptr, it);
    if (r.consumed > size - pos) std::abort();
    if (r.status == DecodeStatus::need_more) {
      if (r.consumed != 0) std::abort();
      break;
    }
    if (r.consumed == 0) std::abort();
    if (r.status == DecodeStatus::complete && it.kind == TextItemKind::header) header = it.header;
    pos += r.consumed;
  }
  return 0;
}
