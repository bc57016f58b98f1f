// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/devices/onvif_simulator.h"

#include <httplib.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "reach/surveillance/devices/device_error.h"
#include "reach/surveillance/devices/onvif_auth.h"
#include "reach/surveillance/devices/onvif_messages.h"

namespace reach::surveillance::onvif {

namespace {

constexpr const char* kRealm = "reach-onvif-simulator";
constexpr const char* kGenericPanTilt =
    "http://www.onvif.org/ver10/tptz/PanTiltSpaces/PositionGenericSpace";
constexpr const char* kGenericZoom =
    "http://www.onvif.org/ver10/tptz/ZoomSpaces/PositionGenericSpace";
constexpr const char* kTranslationPanTilt =
    "http://www.onvif.org/ver10/tptz/PanTiltSpaces/TranslationGenericSpace";
constexpr const char* kTranslationZoom =
    "http://www.onvif.org/ver10/tptz/ZoomSpaces/TranslationGenericSpace";
constexpr const char* kVelocityPanTilt =
    "http://www.onvif.org/ver10/tptz/PanTiltSpaces/VelocityGenericSpace";
constexpr const char* kVelocityZoom =
    "http://www.onvif.org/ver10/tptz/ZoomSpaces/VelocityGenericSpace";
constexpr const char* kSpeedPanTilt =
    "http://www.onvif.org/ver10/tptz/PanTiltSpaces/GenericSpeedSpace";
constexpr const char* kSpeedZoom =
    "http://www.onvif.org/ver10/tptz/ZoomSpaces/ZoomGenericSpeedSpace";
constexpr double kTiltTop = 20.0 / 90.0;  // the head stops 20 degrees above the horizon

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

XmlElement text(const char* name, std::string value) {
  return {.name = name, .text = std::move(value)};
}

XmlElement space(const char* name, const char* uri, double lo, double hi, bool two_d,
                 double y_hi = std::numeric_limits<double>::quiet_NaN()) {
  XmlElement s{.name = name};
  s.add(text("URI", uri));
  XmlElement& x = s.add({.name = "XRange"});
  x.add(text("Min", num(lo)));
  x.add(text("Max", num(hi)));
  if (two_d) {
    XmlElement& y = s.add({.name = "YRange"});
    y.add(text("Min", num(lo)));
    y.add(text("Max", num(std::isnan(y_hi) ? hi : y_hi)));
  }
  return s;
}

XmlElement spaces(const char* wrapper) {
  XmlElement s{.name = wrapper, .ns = kSchemaNs};
  // What the head does: y stops at kTiltTop, and the space says so (it said [-1, 1] and the
  // head clamped 0.9 to 0.222 in silence).
  s.add(space("AbsolutePanTiltPositionSpace", kGenericPanTilt, -1, 1, true, kTiltTop));
  s.add(space("AbsoluteZoomPositionSpace", kGenericZoom, 0, 1, false));
  s.add(space("RelativePanTiltTranslationSpace", kTranslationPanTilt, -1, 1, true));
  s.add(space("RelativeZoomTranslationSpace", kTranslationZoom, -1, 1, false));
  s.add(space("ContinuousPanTiltVelocitySpace", kVelocityPanTilt, -1, 1, true));
  s.add(space("ContinuousZoomVelocitySpace", kVelocityZoom, -1, 1, false));
  s.add(space("PanTiltSpeedSpace", kSpeedPanTilt, 0, 1, false));
  s.add(space("ZoomSpeedSpace", kSpeedZoom, 0, 1, false));
  return s;
}

XmlElement ptz_configuration(const char* element) {
  XmlElement c{.name = element, .attributes = {{"token", "ptz0"}}};
  c.ns = element == std::string("PTZConfiguration") ? kPtzNs : "";
  XmlElement inner{.name = "Name", .ns = kSchemaNs, .text = "ptz0"};
  c.add(inner);
  c.add({.name = "UseCount", .ns = kSchemaNs, .text = "1"});
  c.add({.name = "NodeToken", .ns = kSchemaNs, .text = "node0"});
  c.add({.name = "DefaultAbsolutePanTiltPositionSpace", .ns = kSchemaNs, .text = kGenericPanTilt});
  c.add({.name = "DefaultAbsoluteZoomPositionSpace", .ns = kSchemaNs, .text = kGenericZoom});
  c.add(
      {.name = "DefaultContinuousPanTiltVelocitySpace", .ns = kSchemaNs, .text = kVelocityPanTilt});
  c.add({.name = "DefaultContinuousZoomVelocitySpace", .ns = kSchemaNs, .text = kVelocityZoom});
  c.add({.name = "DefaultPTZTimeout", .ns = kSchemaNs, .text = "PT5S"});
  return c;
}

struct Fault {
  int status;
  std::string code, subcode, reason;
};

std::string fault_envelope(const Fault& f) {
  XmlElement fault{.name = "Fault", .ns = kSoapNs};
  XmlElement& code = fault.add({.name = "Code"});
  code.add(text("Value", "env:" + f.code));
  XmlElement& sub = code.add({.name = "Subcode"});
  sub.add(text("Value", f.subcode));
  XmlElement& reason = fault.add({.name = "Reason"});
  reason.add({.name = "Text", .attributes = {{"xml:lang", "en"}}, .text = f.reason});
  // The prefixes of the values: declare them where they are used.
  fault.attributes = {{"xmlns:env", kSoapNs}, {"xmlns:ter", "http://www.onvif.org/ver10/error"}};
  return soap_envelope(fault, std::nullopt);
}

double device_now(double offset) {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
             .count() +
         offset;
}

}  // namespace

struct Simulator::Impl {
  httplib::Server server;
};

Simulator::Simulator(SimulatorOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()), head_([&] {
        SimulatedDeviceOptions h;
        h.capabilities.min = {-1, -1, 0};
        h.capabilities.max = {1, kTiltTop, 1};
        h.capabilities.max_speed = {options_.pan_speed, options_.tilt_speed, options_.zoom_speed};
        h.initial = {options_.initial_pan, options_.initial_tilt, options_.initial_zoom};
        return h;
      }()) {
  head_.open();
}

Simulator::~Simulator() {
  stop();
}

PtzState Simulator::state() {
  return head_.read_state();
}

void Simulator::start() {
  auto& svr = impl_->server;
  svr.Post(R"(/onvif/.*)", [this](const httplib::Request& req, httplib::Response& res) {
    int status = 200;
    std::string www;
    const std::string out =
        handle(req.body, req.get_header_value("Authorization"), req.method, req.path, status, www);
    res.status = status;
    if (!www.empty()) {
      // Offer SHA-256 first, MD5 second, as cameras that support both do.
      res.set_header("WWW-Authenticate", www);
      std::string md5 = www;
      md5.replace(md5.find("SHA-256"), 7, "MD5");
      res.headers.emplace("WWW-Authenticate", md5);
    }
    res.set_content(out, "application/soap+xml; charset=utf-8");
  });
  port_ = options_.port > 0
              ? (svr.bind_to_port(options_.host.c_str(), options_.port) ? options_.port : -1)
              : svr.bind_to_any_port(options_.host.c_str());
  if (port_ <= 0)
    throw DeviceError("ONVIF simulator: cannot listen on " + options_.host + ":" +
                      std::to_string(options_.port));
  running_ = true;
  // Idle connections must not starve it: short read and keep-alive timeouts, and more workers
  // than cpp-httplib's default (twenty idle sockets held 8 workers for 5 s each).
  svr.set_read_timeout(0, 500000);
  svr.set_keep_alive_timeout(1);
  svr.new_task_queue = [] { return new httplib::ThreadPool(32); };
  server_thread_ = std::thread([this] { impl_->server.listen_after_bind(); });
  ticker_ = std::thread([this] {
    while (running_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      std::lock_guard lock(mutex_);
      if (velocity_deadline_ >= 0 && steady_clock_seconds()() >= velocity_deadline_) {
        head_.stop();  // ContinuousMove's Timeout ran out
        velocity_deadline_ = -1;
      }
      if (options_.stop_after_requests > 0 && requests_ >= options_.stop_after_requests &&
          impl_->server.is_running())
        impl_->server.stop();
    }
  });
}

void Simulator::stop() {
  running_ = false;
  impl_->server.stop();
  if (server_thread_.joinable()) server_thread_.join();
  if (ticker_.joinable()) ticker_.join();
}

namespace {

void reply_date_and_time(XmlElement& reply, double now) {
  const auto t = std::chrono::system_clock::time_point(
      std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::duration<double>(now)));
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  XmlElement& sdt = reply.add({.name = "SystemDateAndTime"});
  sdt.add({.name = "DateTimeType", .ns = kSchemaNs, .text = "NTP"});
  sdt.add({.name = "DaylightSavings", .ns = kSchemaNs, .text = "false"});
  XmlElement& tz = sdt.add({.name = "TimeZone", .ns = kSchemaNs});
  tz.add(text("TZ", "UTC0"));
  XmlElement& utc = sdt.add({.name = "UTCDateTime", .ns = kSchemaNs});
  XmlElement& time = utc.add({.name = "Time"});
  time.add(text("Hour", std::to_string(tm.tm_hour)));
  time.add(text("Minute", std::to_string(tm.tm_min)));
  time.add(text("Second", std::to_string(tm.tm_sec)));
  XmlElement& date = utc.add({.name = "Date"});
  date.add(text("Year", std::to_string(tm.tm_year + 1900)));
  date.add(text("Month", std::to_string(tm.tm_mon + 1)));
  date.add(text("Day", std::to_string(tm.tm_mday)));
}

void reply_services(XmlElement& reply, const std::string& base) {
  const std::pair<const char*, const char*> services[] = {{kDeviceNs, "/onvif/device_service"},
                                                          {kMediaNs, "/onvif/media_service"},
                                                          {kPtzNs, "/onvif/ptz_service"}};
  for (const auto& [ns, p] : services) {
    XmlElement& s = reply.add({.name = "Service"});
    s.add(text("Namespace", ns));
    s.add(text("XAddr", base + p));
    XmlElement& v = s.add({.name = "Version"});
    v.add({.name = "Major", .ns = kSchemaNs, .text = "2"});
    v.add({.name = "Minor", .ns = kSchemaNs, .text = "4"});
  }
}

void reply_capabilities(XmlElement& reply, const std::string& base) {
  XmlElement& caps = reply.add({.name = "Capabilities", .ns = kSchemaNs});
  caps.add({.name = "Device"}).add(text("XAddr", base + "/onvif/device_service"));
  caps.add({.name = "Media"}).add(text("XAddr", base + "/onvif/media_service"));
  caps.add({.name = "PTZ"}).add(text("XAddr", base + "/onvif/ptz_service"));
}

void reply_profiles(XmlElement& reply) {
  XmlElement& p =
      reply.add({.name = "Profiles", .attributes = {{"token", "profile0"}, {"fixed", "true"}}});
  p.add({.name = "Name", .ns = kSchemaNs, .text = "main"});
  XmlElement& vsc = p.add(
      {.name = "VideoSourceConfiguration", .ns = kSchemaNs, .attributes = {{"token", "vsc0"}}});
  vsc.add(text("Name", "vsc0"));
  vsc.add(text("UseCount", "1"));
  vsc.add(text("SourceToken", "vs0"));
  vsc.add({.name = "Bounds",
           .attributes = {{"x", "0"}, {"y", "0"}, {"width", "640"}, {"height", "480"}}});
  XmlElement& vec = p.add(
      {.name = "VideoEncoderConfiguration", .ns = kSchemaNs, .attributes = {{"token", "vec0"}}});
  vec.add(text("Name", "vec0"));
  vec.add(text("UseCount", "1"));
  vec.add(text("Encoding", "H264"));
  XmlElement& res = vec.add({.name = "Resolution"});
  res.add(text("Width", "640"));
  res.add(text("Height", "480"));
  vec.add(text("Quality", "5"));
  XmlElement pc = ptz_configuration("PTZConfiguration");
  pc.ns = kSchemaNs;
  p.add(pc);
}

void reply_video_sources(XmlElement& reply) {
  XmlElement& v = reply.add({.name = "VideoSources", .attributes = {{"token", "vs0"}}});
  v.add({.name = "Framerate", .ns = kSchemaNs, .text = "25"});
  XmlElement& r = v.add({.name = "Resolution", .ns = kSchemaNs});
  r.add(text("Width", "640"));
  r.add(text("Height", "480"));
}

void reply_nodes(XmlElement& reply, const std::string& op) {
  XmlElement& n = reply.add({.name = op == "GetNodes" ? "PTZNode" : "PTZNode",
                             .attributes = {{"token", "node0"}, {"FixedHomePosition", "false"}}});
  n.add({.name = "Name", .ns = kSchemaNs, .text = "reach simulated head"});
  n.add(spaces("SupportedPTZSpaces"));
  n.add({.name = "MaximumNumberOfPresets", .ns = kSchemaNs, .text = "0"});
  n.add({.name = "HomeSupported", .ns = kSchemaNs, .text = "false"});
}

void reply_configuration_options(XmlElement& reply) {
  XmlElement& o = reply.add({.name = "PTZConfigurationOptions"});
  o.add(spaces("Spaces"));
  XmlElement& t = o.add({.name = "PTZTimeout", .ns = kSchemaNs});
  t.add(text("Min", "PT0S"));
  t.add(text("Max", "PT60S"));
}

void reply_service_capabilities(XmlElement& reply) {
  reply.add({.name = "Capabilities",
             .attributes = {{"EFlip", "false"},
                            {"Reverse", "false"},
                            {"MoveStatus", "true"},
                            {"StatusPosition", "true"}}});
}

}  // namespace

// A bounded table: the oldest nonce goes when it is full (a flood of challenges cannot grow it).
void Simulator::issue_digest_nonce(const std::string& nonce, double now) {
  if (digest_nonces_.size() >= kMaxDigestNonces) {
    auto oldest = digest_nonces_.begin();
    for (auto it = digest_nonces_.begin(); it != digest_nonces_.end(); ++it)
      if (it->second.issued < oldest->second.issued) oldest = it;
    digest_nonces_.erase(oldest);
  }
  digest_nonces_[nonce] = {now, 0};
}

// HTTP Digest, the transport's authentication (RFC 7616), where the simulator asks for it.
void Simulator::check_http_digest(const std::string& authorization, const std::string& method,
                                  const std::string& path, double now, std::string& www) {
  bool ok = false;
  if (authorization.rfind("Digest", 0) == 0) {
    auto p = parse_digest_authorization(authorization);
    const std::string algorithm = p.count("algorithm") ? p["algorithm"] : "MD5";
    // Nonces expire after kDigestNonceLife s; each nc of a nonce counts once (RFC 7616 3.4: a
    // replayed Authorization header is refused).
    for (auto it = digest_nonces_.begin(); it != digest_nonces_.end();)
      it = now - it->second.issued > kDigestNonceLife ? digest_nonces_.erase(it) : std::next(it);
    auto known = digest_nonces_.find(p["nonce"]);
    long nc = -1;
    try {
      nc = std::stol(p["nc"], nullptr, 16);
    } catch (const std::exception&) {
      nc = -1;
    }
    if (known != digest_nonces_.end() && nc > known->second.last_nc &&
        p["username"] == options_.user && p["realm"] == kRealm &&
        (algorithm == "MD5" || algorithm == "SHA-256")) {
      const std::string expect =
          http_digest_response(algorithm, options_.user, kRealm, options_.password, method,
                               p["uri"], p["nonce"], p["nc"], p["cnonce"], p["qop"]);
      ok = expect == p["response"] && (p["uri"] == path || p["uri"].rfind(path, 0) == 0);
      if (ok) known->second.last_nc = nc;
    }
  }
  if (!ok) {
    const std::string nonce = base64_encode(random_bytes(16));
    issue_digest_nonce(nonce, now);
    www = std::string("Digest realm=\"") + kRealm + "\", qop=\"auth\", nonce=\"" + nonce +
          "\", algorithm=SHA-256";
    throw Fault{401, "Sender", "ter:NotAuthorized", "HTTP Digest authentication is required"};
  }
}

// WS-Security's UsernameToken, the message's authentication (ONVIF Core 5.12).
void Simulator::check_ws_security(const XmlDocument& doc, double now) {
  // Only in the SOAP Header's Security element (a token in the Body is not one).
  auto header = doc.root().find({"Header"});
  auto security = header ? header.find({"Security"}) : XmlDocument::Node{};
  auto token = security ? security.find({"UsernameToken"}) : XmlDocument::Node{};
  if (!token)
    throw Fault{400, "Sender", "ter:NotAuthorized",
                "The action requested requires authorization and the sender is not "
                "authorized (no WS-Security UsernameToken)"};
  const std::string user = token.find({"Username"}).text();
  const std::string digest = token.find({"Password"}).text();
  const std::string nonce = token.find({"Nonce"}).text();
  const std::string created = token.find({"Created"}).text();
  bool good = user == options_.user && !nonce.empty() && !created.empty();
  double created_s = 0;
  if (good) {
    try {
      created_s =
          std::chrono::duration<double>(parse_xsd_datetime(created).time_since_epoch()).count();
      good = password_digest(nonce, created, options_.password) == digest;
    } catch (const DeviceError&) {
      good = false;
    }
  }
  if (!good)
    throw Fault{400, "Sender", "ter:NotAuthorized",
                "The action requested requires authorization and the sender is not "
                "authorized"};
  if (std::abs(created_s - now) > options_.skew_tolerance_s)
    throw Fault{400, "Sender", "ter:NotAuthorized",
                "the UsernameToken's Created time is " + num(created_s - now) +
                    " s from the device's clock (tolerance " + num(options_.skew_tolerance_s) +
                    " s): call GetSystemDateAndTime"};
  for (auto it = seen_nonces_.begin(); it != seen_nonces_.end();)
    it = now - it->second > 2 * options_.skew_tolerance_s ? seen_nonces_.erase(it) : std::next(it);
  if (!seen_nonces_.emplace(nonce, now).second)
    throw Fault{400, "Sender", "ter:NotAuthorized", "a replayed nonce"};
}

// AbsoluteMove, RelativeMove, ContinuousMove.
void Simulator::move(const std::string& op, const XmlDocument::Node& content) {
  const char* what = op == "AbsoluteMove"   ? "Position"
                     : op == "RelativeMove" ? "Translation"
                                            : "Velocity";
  auto vec = content.find({what});
  if (!vec) throw Fault{400, "Sender", "ter:InvalidArgVal", std::string("no ") + what};
  auto pt = vec.find({"PanTilt"});
  auto z = vec.find({"Zoom"});
  for (auto n : {pt, z})
    if (n) {
      auto sp = n.attribute("space");
      if (sp && !sp->empty() && *sp != kGenericPanTilt && *sp != kGenericZoom &&
          *sp != kTranslationPanTilt && *sp != kTranslationZoom && *sp != kVelocityPanTilt &&
          *sp != kVelocityZoom)
        throw Fault{400, "Sender", "ter:InvalidArgVal",
                    "space " + *sp + " is not supported (ter:SpaceNotSupported)"};
    }
  const PtzState s = head_.read_state();
  double px = s.pan, py = s.tilt, pz = s.zoom;
  try {
    if (op == "ContinuousMove") {
      const double vx = pt ? pt.number("x") : 0, vy = pt ? pt.number("y") : 0;
      const double vz = z ? z.number("x") : 0;
      if (std::abs(vx) > 1 || std::abs(vy) > 1 || std::abs(vz) > 1)
        throw Fault{400, "Sender", "ter:InvalidArgVal", "a velocity outside [-1, 1]"};
      double timeout = 5;
      if (auto t = content.find({"Timeout"})) timeout = parse_duration(t.text());
      head_.set_velocity(vx * options_.pan_speed, vy * options_.tilt_speed,
                         vz * options_.zoom_speed);
      velocity_deadline_ = steady_clock_seconds()() + timeout;
    } else {
      if (pt) {
        px = (op == "RelativeMove" ? px : 0) + pt.number("x");
        py = (op == "RelativeMove" ? py : 0) + pt.number("y");
      }
      if (z) pz = (op == "RelativeMove" ? pz : 0) + z.number("x");
      if (std::abs(px) > 1 || py < -1 || py > kTiltTop || pz < 0 || pz > 1)
        throw Fault{400, "Sender", "ter:InvalidArgVal",
                    "the position is outside the space's range (ter:InvalidPosition)"};
      // Speed: a fraction of each axis' full speed, x for pan and y for tilt (0: full).
      std::array<double, 3> speed{0, 0, 0};
      if (auto sp = content.find({"Speed"})) {
        if (auto spt = sp.find({"PanTilt"})) {
          const double sx = spt.number("x"), sy = spt.number("y");
          if (sx < 0 || sx > 1 || sy < 0 || sy > 1)
            throw Fault{400, "Sender", "ter:InvalidArgVal", "a speed outside [0, 1]"};
          speed[0] = sx * options_.pan_speed;
          speed[1] = sy * options_.tilt_speed;
        }
        if (auto sz = sp.find({"Zoom"})) speed[2] = sz.number("x") * options_.zoom_speed;
      }
      head_.move_to_at(px, py, pz, speed);
      velocity_deadline_ = -1;
    }
  } catch (const DeviceError& e) {
    throw Fault{400, "Sender", "ter:InvalidArgVal", e.what()};
  }
  ++moves_;
}

void Simulator::reply_status(XmlElement& reply, double now) {
  const PtzState s = head_.read_state();
  XmlElement& st = reply.add({.name = "PTZStatus"});
  XmlElement& pos = st.add({.name = "Position", .ns = kSchemaNs});
  pos.add({.name = "PanTilt",
           .attributes = {{"space", kGenericPanTilt}, {"x", num(s.pan)}, {"y", num(s.tilt)}}});
  pos.add({.name = "Zoom", .attributes = {{"space", kGenericZoom}, {"x", num(s.zoom)}}});
  XmlElement& ms = st.add({.name = "MoveStatus", .ns = kSchemaNs});
  ms.add(text("PanTilt", s.moving ? "MOVING" : "IDLE"));
  ms.add(text("Zoom", "IDLE"));
  const auto t = std::chrono::system_clock::time_point(
      std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::duration<double>(now)));
  st.add({.name = "UtcTime", .ns = kSchemaNs, .text = xsd_datetime(t, false)});
}

std::string Simulator::handle(const std::string& body, const std::string& authorization,
                              const std::string& method, const std::string& path, int& status,
                              std::string& www) {
  ++requests_;
  try {
    if (body.empty() && options_.http_digest) {
      // A client probing for the authentication scheme (libcurl sends an empty POST first).
      std::lock_guard lock(mutex_);
      const std::string nonce = base64_encode(random_bytes(16));
      issue_digest_nonce(nonce, device_now(options_.clock_offset_s));
      www = std::string("Digest realm=\"") + kRealm + "\", qop=\"auth\", nonce=\"" + nonce +
            "\", algorithm=SHA-256";
      throw Fault{401, "Sender", "ter:NotAuthorized", "HTTP Digest authentication is required"};
    }
    XmlDocument doc = XmlDocument::parse(body, "the request");
    auto content = doc.body_content();
    if (!content) throw Fault{400, "Sender", "ter:WellFormed", "no SOAP Body"};
    const std::string op = content.name();
    const double now = device_now(options_.clock_offset_s);
    std::lock_guard lock(mutex_);
    if (op != "GetSystemDateAndTime") {
      // HTTP Digest first (the transport), then WS-Security (the message).
      if (options_.http_digest) check_http_digest(authorization, method, path, now, www);
      check_ws_security(doc, now);
    }
    if (auto token = content.find({"ProfileToken"}); token && token.text() != "profile0")
      throw Fault{400, "Sender", "ter:NoProfile",
                  "the requested profile token does not exist (ter:NoProfile)"};
    XmlElement reply{.name = op + "Response"};
    auto service_ns = content.ns();
    reply.ns = service_ns.empty() ? kPtzNs : service_ns;
    const std::string base = "http://" + options_.host + ":" + std::to_string(port_);
    if (op == "GetSystemDateAndTime") {
      reply_date_and_time(reply, now);
    } else if (op == "GetServices") {
      reply_services(reply, base);
    } else if (op == "GetCapabilities") {
      reply_capabilities(reply, base);
    } else if (op == "GetProfiles") {
      reply_profiles(reply);
    } else if (op == "GetVideoSources") {
      reply_video_sources(reply);
    } else if (op == "GetNodes" || op == "GetNode") {
      reply_nodes(reply, op);
    } else if (op == "GetConfigurations" || op == "GetConfiguration") {
      reply.add(ptz_configuration("PTZConfiguration"));
    } else if (op == "GetConfigurationOptions") {
      reply_configuration_options(reply);
    } else if (op == "GetServiceCapabilities") {
      reply_service_capabilities(reply);
    } else if (op == "AbsoluteMove" || op == "RelativeMove" || op == "ContinuousMove") {
      move(op, content);
    } else if (op == "Stop") {
      head_.stop();
      velocity_deadline_ = -1;
    } else if (op == "GetStatus") {
      reply_status(reply, now);
    } else {
      // ONVIF Core 5.11.2.3: env:Receiver, ter:ActionNotSupported, HTTP 500.
      throw Fault{500, "Receiver", "ter:ActionNotSupported",
                  "the simulator does not implement " + op};
    }
    status = 200;
    return soap_envelope(reply, std::nullopt);
  } catch (const Fault& f) {
    if (f.subcode == "ter:NotAuthorized") ++refused_;
    status = f.status;
    return fault_envelope(f);
  } catch (const DeviceError& e) {
    status = 400;
    return fault_envelope({400, "Sender", "ter:WellFormed", e.what()});
  }
}

}  // namespace reach::surveillance::onvif
