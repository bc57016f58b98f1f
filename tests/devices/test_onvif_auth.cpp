// SPDX-License-Identifier: Apache-2.0
// ONVIF authentication: the WS-Security PasswordDigest vectors (ONVIF Application Programmer's
// Guide; a capture of npm onvif@0.8.3) and the HTTP Digest vectors of RFC 2617 section 3.5
// (MD5) and RFC 7616 section 3.9.1 (SHA-256). The WS-Security vectors are reused by SharpOnvif,
// IRIS/MnDOT's WSUsernameTokenTest and ArduPilot's AP_ONVIF.cpp; each was recomputed by hand.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "reach/core/error.h"
#include "reach/surveillance/devices/device_error.h"
#include "reach/surveillance/devices/onvif_auth.h"

using namespace reach::surveillance::onvif;

TEST_CASE("WS-Security PasswordDigest: the published vectors", "[devices][onvif]") {
  CHECK(password_digest("LKqI6G/AikKCQrN0zqZFlg==", "2010-09-16T07:50:45Z", "userpassword") ==
        "tuOSpGlFlIXsozq4HFNeeGeFLEI=");
  CHECK(password_digest("W42ttmWGON2mXzK5lCPTrQ==", "2014-12-24T19:14:37.017Z", "9999") ==
        "cXyaJlhtHBJ8IoSDkaZFUHbcLkc=");
  // One character of the Created text changes the digest (it is hashed as sent).
  CHECK(password_digest("W42ttmWGON2mXzK5lCPTrQ==", "2014-12-24T19:14:37.017", "9999") !=
        "cXyaJlhtHBJ8IoSDkaZFUHbcLkc=");
}

TEST_CASE("HTTP Digest: the RFC vectors", "[devices][onvif]") {
  CHECK(http_digest_response("MD5", "Mufasa", "testrealm@host.com", "Circle Of Life", "GET",
                             "/dir/index.html", "dcd98b7102dd2f0e8b11d0f600bfb0c093", "00000001",
                             "0a4f113b", "auth") == "6629fae49393a05397450978507c4ef1");
  CHECK(http_digest_response("SHA-256", "Mufasa", "http-auth@example.org", "Circle of Life", "GET",
                             "/dir/index.html", "7ypf/xlj9XXwfDPEoM4URrv/xwf94BcCAzFZH4GiTo0v",
                             "00000001", "f2/wE4q74E6zIJEtWaHKaf5wv/H5QzzpXusqGemxURZJ", "auth") ==
        "753927fa0e85d155564e2e272a28d1802ca10daf4496794697cf8db5856cb6c1");
  CHECK_THROWS_AS(hex_digest("SHA-1024", "x"), reach::surveillance::DeviceError);
}

TEST_CASE("HTTP Digest: challenges as real devices send them", "[devices][onvif]") {
  // Sony SRG-XP1 style: several qop values; choose auth.
  auto c = parse_digest_challenge(
      R"(Digest realm="Sony Network Camera SRG-XP1", nonce="abc,def", algorithm=MD5, qop="auth,auth-int", stale=FALSE)");
  CHECK(c.realm == "Sony Network Camera SRG-XP1");
  CHECK(c.nonce == "abc,def");  // a comma inside quotes
  CHECK(c.qop == "auth");
  CHECK(c.algorithm == "MD5");
  CHECK_FALSE(c.stale);
  CHECK_THROWS_AS(parse_digest_challenge(R"(Digest realm="r", qop="auth-int", nonce="n")"),
                  reach::surveillance::DeviceError);
  CHECK_THROWS_AS(parse_digest_challenge("Basic realm=\"r\""), reach::surveillance::DeviceError);
  auto a = parse_digest_authorization(
      R"(Digest username="Mufasa", realm="testrealm@host.com", uri="/dir/index.html", qop=auth, nc=00000001)");
  CHECK(a["username"] == "Mufasa");
  CHECK(a["qop"] == "auth");
  CHECK(a["nc"] == "00000001");
}

TEST_CASE("Base64 and xsd:dateTime round trips", "[devices][onvif]") {
  const std::vector<std::uint8_t> bytes = {0, 1, 2, 250, 251, 252, 253};
  for (std::size_t n = 0; n <= bytes.size(); ++n) {
    std::vector<std::uint8_t> b(bytes.begin(), bytes.begin() + static_cast<long>(n));
    CHECK(base64_decode(base64_encode(b)) == b);
  }
  CHECK(base64_encode(std::vector<std::uint8_t>{'M', 'a'}) == "TWE=");
  CHECK_THROWS_AS(base64_decode("abc"), reach::surveillance::DeviceError);
  // More padding than data: "====" took the length below 0 and asked for 2^64 bytes (a
  // WS-Security Nonce is attacker-controlled input to the simulator).
  for (const char* bad : {"====", "A===", "QQ====", "========"}) {
    INFO(bad);
    CHECK_THROWS_AS(base64_decode(bad), reach::surveillance::DeviceError);
  }
  CHECK(base64_decode("QQ==") == std::vector<std::uint8_t>{'A'});
  const auto t = parse_xsd_datetime("2014-12-24T19:14:37.017Z");
  CHECK(xsd_datetime(t) == "2014-12-24T19:14:37.017Z");
  CHECK(xsd_datetime(t, false) == "2014-12-24T19:14:37Z");
  CHECK(parse_xsd_datetime("2014-12-24T20:14:37+01:00") ==
        parse_xsd_datetime("2014-12-24T19:14:37Z"));
  CHECK_THROWS_AS(parse_xsd_datetime("yesterday"), reach::surveillance::DeviceError);
  CHECK(random_bytes(16).size() == 16);
}

TEST_CASE("Password files must be private to their owner", "[devices][onvif]") {
  const auto dir =
      std::filesystem::temp_directory_path() / ("reach-pw-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto f = dir / "password";
  std::ofstream(f) << "s3cret\n";
  ::chmod(f.c_str(), 0644);
  CHECK_THROWS_WITH(read_password_file(f.string()), Catch::Contains("chmod 600"));
  ::chmod(f.c_str(), 0600);
  CHECK(read_password_file(f.string()) == "s3cret");  // one trailing newline dropped
  CHECK_THROWS_AS(read_password_file((dir / "missing").string()), reach::surveillance::DeviceError);
  CHECK_THROWS_AS(read_password_file(dir.string()),
                  reach::surveillance::DeviceError);  // a directory
  const auto c = load_credentials("admin", f.string());
  CHECK(c.user == "admin");
  CHECK(c.password == "s3cret");
  std::filesystem::remove_all(dir);
}
