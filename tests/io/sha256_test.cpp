// SHA-256 (src/io/sha256.cpp) against the FIPS 180-2 / NIST example vectors, incrementally
// and from a file.
#include <gtest/gtest.h>

#include <string>

#include "io/sha256.h"
#include "test_util.h"

namespace peakcast::io {
namespace {

TEST(Sha256, NistVectors) {
  EXPECT_EQ(sha256Hex("", 0), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc", 3), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string two = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  EXPECT_EQ(sha256Hex(two.data(), two.size()), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const std::string million(1000000, 'a');
  EXPECT_EQ(sha256Hex(million.data(), million.size()),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalEqualsOneShotAndFile) {
  std::string text;
  for (int i = 0; i < 1000; ++i) text += char('a' + i % 26) + std::to_string(i);
  const std::string whole = sha256Hex(text.data(), text.size());
  for (std::size_t chunk : {1u, 3u, 63u, 64u, 65u, 1000u}) {
    Sha256 s;
    for (std::size_t at = 0; at < text.size(); at += chunk) s.update(text.data() + at, std::min(chunk, text.size() - at));
    EXPECT_EQ(s.hexDigest(), whole) << chunk;
  }
  peakcast::test::TempDir dir;
  peakcast::test::writeText(dir.file("t.txt"), text);
  EXPECT_EQ(*sha256File(dir.file("t.txt")), whole);
  EXPECT_FALSE(sha256File(dir.file("missing.txt")));
}

}  // namespace
}  // namespace peakcast::io
