// The snapshot sections' output stream: the same bytes as std::ostringstream, handed over by
// move.
#include "mapping/io/string_sink.h"

#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "mapping/io/binary_stream.h"

namespace changemon {
namespace {

// Writes the same mix as the state's sections do: tagged headers, numbers, strings, vectors,
// single characters and one large block.
void writeMix(std::ostream& os) {
  const char tag[4] = {'T', 'E', 'S', 'T'};
  binio::putHeader(os, tag, 3);
  binio::put<int64_t>(os, -1234567890123);
  binio::put<double>(os, 0.1);
  binio::putString(os, "view_history");
  std::vector<uint16_t> depths(1000);
  for (size_t i = 0; i < depths.size(); ++i) depths[i] = static_cast<uint16_t>(i * 37);
  binio::putVector(os, depths);
  os.put('x');
  os << "frames_integrated " << 300 << '\n';
  const std::string block(3 << 20, '\x5a');
  os.write(block.data(), static_cast<std::streamsize>(block.size()));
}

TEST(StringSink, WritesTheBytesAnOstringstreamWritesAndHandsThemOver) {
  std::ostringstream reference(std::ios::binary);
  writeMix(reference);
  StringSink sink;
  writeMix(sink);
  ASSERT_TRUE(sink.good());
  const std::string got = sink.take();
  EXPECT_EQ(got.size(), reference.str().size());
  EXPECT_TRUE(got == reference.str());
  // Taken: the sink starts again from nothing.
  EXPECT_TRUE(sink.take().empty());
  sink << "next";
  EXPECT_EQ(sink.take(), "next");
}

}  // namespace
}  // namespace changemon
