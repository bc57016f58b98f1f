// SPDX-License-Identifier: Apache-2.0
// The Pelco-D codec against the frames published with Pelco-D code and tutorials (commfront,
// MissionPlanner's Pelco.cs comments, RogerHardiman/node-ptz-decoder, fparat/pelcodrs, vendor
// manuals; each checksum recomputed by hand), the known-wrong vectors of public code, and the
// stream parser on garbage, split reads and back-to-back frames.
#include <catch2/catch.hpp>

#include "reach/surveillance/devices/pelco_d.h"

using namespace reach::surveillance;
using namespace reach::surveillance::pelco_d;

namespace {
std::string hex(const Frame& f) {
  return to_hex(encode(f));
}
}  // namespace

TEST_CASE("Pelco-D: the standard commands encode to the published frames", "[devices][pelco]") {
  // commfront tutorial, MissionPlanner Pelco.cs comments, RogerHardiman/node-ptz-decoder tests.
  CHECK(hex(motion(1, kTiltUp, 0, 0x3F)) == "FF 01 00 08 00 3F 48");
  CHECK(hex(motion(1, kPanLeft, 0x3F, 0)) == "FF 01 00 04 3F 00 44");
  CHECK(hex(motion(1, kPanRight, 0x3F, 0)) == "FF 01 00 02 3F 00 42");
  CHECK(hex(motion(1, kPanRight, 0x20, 0)) == "FF 01 00 02 20 00 23");
  CHECK(hex(motion(1, kTiltDown, 0, 0x20)) == "FF 01 00 10 00 20 31");
  CHECK(hex(motion(1, kTiltUp, 0, 0x20)) == "FF 01 00 08 00 20 29");
  CHECK(hex(motion(1, kPanLeft, 0x20, 0)) == "FF 01 00 04 20 00 25");
  CHECK(hex(motion(1, kPanLeft, 0x40, 0)) == "FF 01 00 04 40 00 45");  // turbo
  CHECK(hex(stop(1)) == "FF 01 00 00 00 00 01");
  CHECK(hex(motion(1, kZoomTele, 0, 0)) == "FF 01 00 20 00 00 21");
  CHECK(hex(motion(1, kZoomWide, 0, 0)) == "FF 01 00 40 00 00 41");
  CHECK(hex(Frame{1, 0x00, 0x80, 0, 0}) == "FF 01 00 80 00 00 81");  // focus far
  CHECK(hex(Frame{1, 0x01, 0x00, 0, 0}) == "FF 01 01 00 00 00 02");  // focus near
  CHECK(hex(Frame{1, 0x02, 0x00, 0, 0}) == "FF 01 02 00 00 00 03");  // iris open
  CHECK(hex(Frame{1, 0x04, 0x00, 0, 0}) == "FF 01 04 00 00 00 05");  // iris close
  CHECK(hex(Frame{1, 0x88, 0, 0, 0}) == "FF 01 88 00 00 00 89");     // camera on (pelcodrs)
  CHECK(hex(Frame{1, 0x08, 0, 0, 0}) == "FF 01 08 00 00 00 09");     // camera off
  CHECK(hex(Frame{10, 0x88, 0x90, 0x00, 0x20}) == "FF 0A 88 90 00 20 42");
  CHECK(hex(motion(2, kPanLeft, 0x20, 0)) == "FF 02 00 04 20 00 26");
  CHECK(hex(stop(2)) == "FF 02 00 00 00 00 02");
}

TEST_CASE("Pelco-D: the extended commands encode to the published frames", "[devices][pelco]") {
  CHECK(hex(extended(1, kSetPreset, 7)) == "FF 01 00 03 00 07 0B");
  CHECK(hex(extended(1, kGoToPreset, 7)) == "FF 01 00 07 00 07 0F");
  CHECK(hex(extended(1, kSetPreset, 1)) == "FF 01 00 03 00 01 05");
  CHECK(hex(extended(1, kGoToPreset, 1)) == "FF 01 00 07 00 01 09");
  CHECK(hex(extended(1, kClearPreset, 1)) == "FF 01 00 05 00 01 07");
  CHECK(hex(extended(1, 0x09, 5)) == "FF 01 00 09 00 05 0F");  // set aux 5
  CHECK(hex(extended(1, 0x0B, 5)) == "FF 01 00 0B 00 05 11");  // clear aux 5
  CHECK(hex(extended(1, 0x25, 3)) == "FF 01 00 25 00 03 29");  // zoom speed 3
  CHECK(hex(extended(1, kSetPan, centidegrees(0))) == "FF 01 00 4B 00 00 4C");
  CHECK(hex(extended(1, kSetPan, centidegrees(90))) == "FF 01 00 4B 23 28 97");
  CHECK(hex(extended(1, kSetPan, centidegrees(359.99))) == "FF 01 00 4B 8C 9F 77");
  CHECK(hex(extended(1, kSetTilt, centidegrees(45))) == "FF 01 00 4D 11 94 F3");
  CHECK(hex(extended(1, kSetTilt, 36000)) == "FF 01 00 4D 8C A0 7A");  // a public driver's "0"
  CHECK(hex(extended(1, kSetZoom, 0x8000)) == "FF 01 00 4F 80 00 D0");
  CHECK(hex(extended(1, kQueryPan, 0)) == "FF 01 00 51 00 00 52");
  CHECK(hex(extended(1, kQueryTilt, 0)) == "FF 01 00 53 00 00 54");
  CHECK(hex(extended(1, kQueryZoom, 0)) == "FF 01 00 55 00 00 56");
  CHECK(hex(extended(1, kPanResponse, 18000)) == "FF 01 00 59 46 50 F0");
  CHECK(hex(extended(12, kClearPreset, 15)) == "FF 0C 00 05 00 0F 20");
  CHECK(hex(extended(255, kGoToPreset, 255)) == "FF FF 00 07 00 FF 05");
  CHECK(hex(Frame{11, 0x00, 0x15, 0x20, 0x46}) == "FF 0B 00 15 20 46 86");  // write 'F' at 32
  CHECK(hex(extended(12, 0x25, 1)) == "FF 0C 00 25 00 01 32");
  CHECK(hex(extended(12, 0x27, 3)) == "FF 0C 00 27 00 03 36");
}

TEST_CASE("Pelco-D: every published vector decodes with a valid checksum", "[devices][pelco]") {
  const char* vectors[] = {"FF 01 00 08 00 3F 48", "FF 01 00 04 3F 00 44", "FF 01 00 02 3F 00 42",
                           "FF 01 00 02 20 00 23", "FF 01 00 10 20 00 31", "FF 01 00 10 00 20 31",
                           "FF 01 00 08 00 20 29", "FF 01 00 04 20 00 25", "FF 01 00 04 40 00 45",
                           "FF 01 00 00 00 00 01", "FF 01 00 20 00 00 21", "FF 01 00 40 00 00 41",
                           "FF 01 00 80 00 00 81", "FF 01 01 00 00 00 02", "FF 01 02 00 00 00 03",
                           "FF 01 04 00 00 00 05", "FF 01 00 03 00 07 0B", "FF 01 00 07 00 07 0F",
                           "FF 01 00 03 00 01 05", "FF 01 00 07 00 01 09", "FF 01 00 05 00 01 07",
                           "FF 01 00 09 00 05 0F", "FF 01 00 0B 00 05 11", "FF 01 00 25 00 03 29",
                           "FF 01 00 4B 00 00 4C", "FF 01 00 4B 23 28 97", "FF 01 00 4B 8C 9F 77",
                           "FF 01 00 4D 11 94 F3", "FF 01 00 4D 8C A0 7A", "FF 01 00 4F 80 00 D0",
                           "FF 01 00 51 00 00 52", "FF 01 00 53 00 00 54", "FF 01 00 55 00 00 56",
                           "FF 01 00 59 46 50 F0", "FF 01 88 00 00 00 89", "FF 01 08 00 00 00 09",
                           "FF 0A 88 90 00 20 42", "FF 02 00 04 20 00 26", "FF 02 00 00 00 00 02",
                           "FF 0C 00 05 00 0F 20", "FF FF 00 07 00 FF 05", "FF 0B 00 15 20 46 86",
                           "FF 0C 00 25 00 01 32", "FF 0C 00 27 00 03 36"};
  for (const char* v : vectors) {
    INFO(v);
    const auto bytes = parse_hex(v);
    auto d = decode(bytes);
    REQUIRE(d);
    CHECK(d->checksum_valid);
    CHECK(to_hex(encode(d->frame)) == v);  // and back
  }
  auto pan = decode(parse_hex("FF 01 00 59 46 50 F0"));
  CHECK(command_name(pan->frame) == "pan-response");
  CHECK(degrees_from(pan->frame.data()) == Approx(-180.0));  // 18000 = 180.00 deg = -180
  CHECK(command_name(decode(parse_hex("FF 0A 88 90 00 20 42"))->frame) ==
        "camera-on+focus-far+tilt-down");
  CHECK(command_name(decode(parse_hex("FF 01 00 07 00 07 0F"))->frame) == "go-to-preset");
}

TEST_CASE("Pelco-D: the known-wrong public vectors are caught", "[devices][pelco]") {
  // MissionPlanner's GenerateCommand adds the sync byte into the checksum: off by -1 mod 256.
  Frame tilt_up = motion(1, kTiltUp, 0, 0x3F);
  const std::uint8_t wrong = static_cast<std::uint8_t>(0xFF + 1 + 0 + 0x08 + 0 + 0x3F);
  CHECK(wrong == 0x47);
  auto d = decode(std::vector<std::uint8_t>{0xFF, 1, 0, 0x08, 0, 0x3F, wrong});
  REQUIRE(d);
  CHECK_FALSE(d->checksum_valid);
  CHECK(checksum(tilt_up) == 0x48);
  // miathedev/pelcod swaps go-to-preset (0x07) and clear-preset (0x05).
  CHECK(encode(extended(1, kGoToPreset, 1))[3] == 0x07);
  CHECK(command_name(decode(parse_hex("FF 01 00 05 00 01 07"))->frame) == "clear-preset");
  // commfront's "tilt down medium" FF 01 00 10 20 00 31 puts the speed in the pan byte: its
  // checksum is valid (the same as the correct frame's), so only lint() can tell.
  auto c = decode(parse_hex("FF 01 00 10 20 00 31"));
  REQUIRE(c->checksum_valid);
  const auto warnings = lint(c->frame);
  REQUIRE(warnings.size() == 2);
  CHECK(warnings[0] == "tilt without tilt speed (data2 = 0)");
  CHECK(lint(decode(parse_hex("FF 01 00 10 00 20 31"))->frame).empty());
  CHECK_FALSE(decode(parse_hex("FE 01 00 00 00 00 01")));  // no sync byte
}

TEST_CASE("Pelco-D: angles in hundredths of a degree wrap modulo 36000", "[devices][pelco]") {
  CHECK(centidegrees(0) == 0);
  CHECK(centidegrees(360) == 0);
  CHECK(centidegrees(-0.01) == 35999);
  CHECK(centidegrees(-90) == 27000);
  CHECK(centidegrees(359.994) == 35999);
  CHECK(centidegrees(359.996) == 0);  // rounds to 36000 = 0
  CHECK(centidegrees(-15) == 34500);  // tilt above the horizon (outof-memory/pelco_control)
  CHECK(degrees_from(27000) == -90.0);
  CHECK(degrees_from(9000) == 90.0);
  CHECK(degrees_from(34500) == -15.0);
}

TEST_CASE("Pelco-D: the stream parser resynchronises", "[devices][pelco]") {
  const auto a = encode(extended(1, kPanResponse, 9000));
  const auto b = encode(extended(1, kTiltResponse, 4500));
  SECTION("garbage, false sync bytes and a bad frame before a good one") {
    StreamParser p;
    std::vector<std::uint8_t> in = {
        0x00, 0x13, 0xFF, 0xFF, 0x7E, 0xFF,
        0x01, 0x00, 0x59, 0x00, 0x00, 0x00};  // the last is a frame with a bad checksum
    in.insert(in.end(), a.begin(), a.end());
    p.feed(in);
    auto f = p.next();
    REQUIRE(f);
    CHECK(f->command2 == kPanResponse);
    CHECK(f->data() == 9000);
    CHECK_FALSE(p.next());
    CHECK(p.discarded() == 12);
  }
  SECTION("split reads, one byte at a time, and back-to-back frames") {
    StreamParser p;
    std::vector<Frame> got;
    std::vector<std::uint8_t> in(a.begin(), a.end());
    in.insert(in.end(), b.begin(), b.end());
    for (std::uint8_t byte : in) {
      p.feed(std::span<const std::uint8_t>(&byte, 1));
      while (auto f = p.next())
        got.push_back(*f);
    }
    REQUIRE(got.size() == 2);
    CHECK(got[0].data() == 9000);
    CHECK(got[1].data() == 4500);
    CHECK(p.discarded() == 0);
  }
  SECTION("a data byte 0xFF is not taken for a sync byte") {
    StreamParser p;
    const auto c = encode(extended(1, kPanResponse, 0xFFFF));  // FF 01 00 59 FF FF 58
    p.feed(c);
    auto f = p.next();
    REQUIRE(f);
    CHECK(f->data() == 0xFFFF);
  }
}

TEST_CASE("Pelco-D: hex parsing accepts the usual notations", "[devices][pelco]") {
  CHECK(parse_hex("FF 01 00 08 00 3F 48").size() == 7);
  CHECK_THROWS_AS(parse_hex("ff0100080003f48"), std::invalid_argument);  // 15 digits
  CHECK(parse_hex("0xFF,0x01") == std::vector<std::uint8_t>{0xFF, 0x01});
  CHECK(parse_hex("ff01") == std::vector<std::uint8_t>{0xFF, 0x01});
  CHECK_THROWS_AS(parse_hex("FF 0G"), std::invalid_argument);
  CHECK_THROWS_AS(parse_hex("FFF"), std::invalid_argument);
}
