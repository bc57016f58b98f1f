// SPDX-License-Identifier: Apache-2.0
// ONVIF replies of real devices: the canned captures of npm onvif@0.8.1's test/serverMockup/
// (MIT licence, tests/devices/onvif_captures/LICENSE.onvif), parsed as a client must, with their
// quirks (a [0, 1] absolute range, a misspelled element, a reply that is not well-formed XML).
// Every expected value below is read off the capture file itself.
#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "reach/core/error.h"
#include "reach/surveillance/devices/device_error.h"
#include "reach/surveillance/devices/onvif_auth.h"
#include "reach/surveillance/devices/onvif_messages.h"

using namespace reach::surveillance::onvif;

namespace {
XmlDocument capture(const std::string& name) {
  std::ifstream in(std::string(REACH_SOURCE_DIR) + "/tests/devices/onvif_captures/" + name);
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  return XmlDocument::parse(ss.str(), name);
}
}  // namespace

TEST_CASE("ONVIF captures: GetStatus", "[devices][onvif]") {
  auto s = parse_status(capture("GetStatus.xml"));
  CHECK(s.pan == -0.864665985);
  CHECK(s.tilt == 0.267444015);
  CHECK(s.zoom == 0.211861998);
  CHECK(s.pan_tilt_space == "http://www.onvif.org/ver10/tptz/PanTiltSpaces/PositionGenericSpace");
  CHECK(s.pan_tilt_move == "IDLE");
  CHECK(s.zoom_move == "IDLE");
  CHECK(s.utc_time == "2014-12-29T20:01:31Z");
}

TEST_CASE("ONVIF captures: GetNodes advertises a [0, 1] absolute space", "[devices][onvif]") {
  auto nodes = parse_nodes(capture("GetNodes.xml"));
  REQUIRE(nodes.size() == 1);
  const auto& n = nodes[0];
  CHECK(n.token == "default");
  REQUIRE(n.absolute_pan_tilt);
  CHECK(n.absolute_pan_tilt->x.min == 0);
  CHECK(n.absolute_pan_tilt->x.max == 1);
  CHECK(n.absolute_pan_tilt->y.max == 1);
  REQUIRE(n.continuous_pan_tilt);
  CHECK(n.continuous_pan_tilt->x.min == -1);
  REQUIRE(n.zoom_speed);
  CHECK(n.zoom_speed->uri == "http://www.onvif.org/ver10/tptz/ZoomSpaces/ZoomGenericSpeedSpace");
  CHECK(n.max_presets == 360);
  CHECK(n.home_supported);
}

TEST_CASE("ONVIF captures: GetConfigurations with its misspelled element", "[devices][onvif]") {
  auto c = parse_configurations(capture("GetConfigurations.xml"));
  REQUIRE(c.size() == 1);
  CHECK(c[0].token == "default");
  CHECK(c[0].node_token == "default");
  CHECK(c[0].default_absolute_pan_tilt_space ==
        "http://www.onvif.org/ver10/tptz/PanTiltSpaces/PositionGenericSpace");
  CHECK(c[0].default_timeout == "PT1093754.348S");
  CHECK(parse_duration(c[0].default_timeout) == Approx(1093754.348));
  CHECK(parse_duration("PT1.5S") == 1.5);
  CHECK(parse_duration("PT1M2S") == 62);
  CHECK(parse_duration("P1DT1H") == 90000);
  CHECK_THROWS_AS(parse_duration("1.5S"), reach::surveillance::DeviceError);
}

TEST_CASE("ONVIF captures: device and media replies", "[devices][onvif]") {
  const auto t = parse_system_date_and_time(capture("GetSystemDateAndTime.xml"));
  CHECK(xsd_datetime(t, false) == "2014-12-24T19:14:37Z");
  auto services = parse_services(capture("GetServices.xml"));
  REQUIRE_FALSE(services.empty());
  bool ptz = false;
  for (const auto& s : services)
    ptz = ptz || s.ns == "http://www.onvif.org/ver20/ptz/wsdl";
  CHECK(ptz);
  // The capture advertises an address that is not the one a client connects to: a client
  // keeps only the path (Client::set_ptz_address; docs/hardware.md).
  CHECK(parse_capabilities_ptz(capture("GetCapabilities.xml")).rfind("http://192.168.", 0) == 0);
  auto profiles = parse_profiles(capture("GetProfiles.xml"));
  REQUIRE_FALSE(profiles.empty());
  CHECK_FALSE(profiles[0].token.empty());
  CHECK(profiles[0].ptz_configuration_token == "default");
}

TEST_CASE("ONVIF captures: move replies are empty, the fault capture is not XML",
          "[devices][onvif]") {
  auto a = capture("ptz.AbsoluteMove.xml");
  CHECK(a.body_content().name() == "AbsoluteMoveResponse");
  CHECK_FALSE(parse_fault(a));
  CHECK(capture("ptz.Stop.xml").body_content().name() == "StopResponse");
  // Error.xml has curly quotes in its XML declaration: a client must survive it.
  CHECK_THROWS_WITH(capture("Error.xml"), Catch::Contains("not well-formed XML"));
}

TEST_CASE("ONVIF: a written envelope reads back, its digest verifies", "[devices][onvif]") {
  XmlElement body{.name = "AbsoluteMove", .ns = kPtzNs};
  body.add({.name = "ProfileToken", .text = "main & <co>"});  // escaped by the writer
  XmlElement& pos = body.add({.name = "Position"});
  pos.add({.name = "PanTilt", .ns = kSchemaNs, .attributes = {{"x", "0.5"}, {"y", "-0.25"}}});
  UsernameToken t{"admin", "", "W42ttmWGON2mXzK5lCPTrQ==", "2014-12-24T19:14:37.017Z"};
  t.password_digest = password_digest(t.nonce, t.created, "9999");
  auto doc = XmlDocument::parse(soap_envelope(body, t), "request");
  CHECK(doc.body_content().name() == "AbsoluteMove");
  CHECK(doc.body_content().ns() == kPtzNs);
  CHECK(doc.body_content().find({"ProfileToken"}).text() == "main & <co>");
  CHECK(doc.body_content().find({"PanTilt"}).number("y") == -0.25);
  auto token = doc.root().find({"UsernameToken"});
  CHECK(token.find({"Password"}).text() == "cXyaJlhtHBJ8IoSDkaZFUHbcLkc=");
  CHECK(token.find({"Created"}).ns() == kWsuNs);
  CHECK(token.find({"Nonce"}).attribute("EncodingType").value() == kBase64Type);
}

TEST_CASE("ONVIF: dates out of the clock's range are refused, not overflowed",
          "[devices][onvif][regression]") {
  // Fuzzer finding (tests/fuzz/fuzz_devices.cpp): the capture with a year of 10^9 overflowed
  // system_clock's nanoseconds (undefined behaviour) in parse_system_date_and_time.
  std::ifstream in(std::string(REACH_SOURCE_DIR) +
                   "/tests/devices/onvif_captures/GetSystemDateAndTime.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string good = ss.str();
  CHECK_NOTHROW(parse_system_date_and_time(XmlDocument::parse(good, "good")));
  for (const char* year : {"1000000000", "-30000", "2263", "1e300", "2014.5"}) {
    INFO(year);
    std::string bad = good;
    bad.replace(bad.find("2014"), 4, year);
    CHECK_THROWS_AS(parse_system_date_and_time(XmlDocument::parse(bad, "bad")),
                    reach::surveillance::DeviceError);
  }
  CHECK_THROWS_AS(parse_xsd_datetime("-999-01-01T00:00:00Z"), reach::surveillance::DeviceError);
  CHECK_THROWS_AS(parse_xsd_datetime("9999-01-01T00:00:00Z"), reach::surveillance::DeviceError);
  CHECK_THROWS_AS(parse_xsd_datetime("2026-13-01T00:00:00Z"), reach::surveillance::DeviceError);
  CHECK_NOTHROW(parse_xsd_datetime("2026-12-22T08:00:00.5+01:30"));
}
