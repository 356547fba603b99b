// controller/deploy: the static i686 build and darwin-deploy, without a robot.
//  * StaticBuild: `file` reports both binaries as static 32-bit Intel 80386 executables; they run under
//    qemu-i386 emulating the Atom N270 (the same Bonnell core as the DARwIn-OP's Z530).
//  * QemuWalk: the static darwin-walk, emulated, walks darwin-sim's ODE robot forward at 0.1 m/s for
//    10 s in lockstep without falling (ground truth) and exits 0.
//  * Deploy: darwin-deploy installs into a scratch directory through a local sshd started here (its
//    own host key, client key and port; key authentication only); the installed unit passes
//    `systemd-analyze verify`, the udev rule a syntax check, the init script `sh -n`; dry run; the
//    error paths each give one line. Udev: `udevadm test` (in a private mount namespace) on the rule.
// The i686 binaries come from the ctest fixture deploy_i686_build (darwin-deploy --build-only).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "darwin/experiment/child_process.hpp"
#include "darwin/experiment/pair_run.hpp"
#include "darwin/experiment/run_table.hpp"

namespace {

namespace fs = std::filesystem;
using darwin::experiment::ChildProcess;
using namespace std::chrono_literals;

const fs::path kBuild = DARWIN_I686_BUILD_DIR;
const fs::path kStaticWalk = kBuild / "controller/app/darwin-walk";
const fs::path kStaticDxl = kBuild / "hil/dxl";
const std::string kDeploy = DARWIN_DEPLOY_SCRIPT;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

fs::path make_temp_dir(const std::string& tag) {
  std::string tmpl = (fs::temp_directory_path() / ("darwin-deploy-" + tag + "-XXXXXX")).string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

// A scratch directory removed at the end of the test (kept if the test failed, for a look).
struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& tag) : dir(make_temp_dir(tag)) {}
  ~Scratch() {
    if (!::testing::Test::HasFailure()) {
      std::error_code ec;
      fs::remove_all(dir, ec);
    } else {
      std::printf("[deploy] kept %s\n", dir.c_str());
    }
  }
};

// The first of `names` on PATH (or given as an absolute path), or "".
std::string find_tool(const std::vector<std::string>& names) {
  const char* path = std::getenv("PATH");
  std::vector<std::string> dirs;
  std::string p = path ? path : "/usr/bin:/bin";
  p += ":/usr/sbin:/sbin";
  std::stringstream ss(p);
  for (std::string d; std::getline(ss, d, ':');) dirs.push_back(d);
  for (const auto& n : names) {
    if (n.front() == '/') {
      if (::access(n.c_str(), X_OK) == 0) return n;
      continue;
    }
    for (const auto& d : dirs)
      if (!d.empty() && ::access((fs::path(d) / n).c_str(), X_OK) == 0) return (fs::path(d) / n).string();
  }
  return "";
}

struct Run {
  int exit_code = -1;
  std::string out, err;
};

Run run(const std::string& exe, const std::vector<std::string>& args, const fs::path& dir, const std::string& tag,
        std::chrono::milliseconds timeout = 120s) {
  ChildProcess p(exe, args, dir, tag);
  Run r;
  if (!p.ok()) {
    r.err = p.error();
    return r;
  }
  r.exit_code = p.wait(timeout);
  r.out = p.stdout_text();
  r.err = p.stderr_text();
  return r;
}

int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

bool is_root() { return ::geteuid() == 0; }

std::string user_name() {
  const passwd* pw = ::getpwuid(::geteuid());
  return pw ? pw->pw_name : "root";
}

// ---- the local sshd -------------------------------------------------------------------------------

// sshd on 127.0.0.1:<free port>, not a daemon, with a generated host key and client key, public-key
// authentication only, for the current user. As root, sshd insists on its privilege-separation
// directory /run/sshd; if the machine has none it runs in a private mount namespace with its own /run
// (unshare -m), so nothing outside the scratch directory is created; where mount namespaces are not
// allowed, /run/sshd is created (as sshd's own service would).
class LocalSshd {
 public:
  // extra_config: more sshd_config lines (e.g. SetEnv PATH=... to give the session other tools).
  explicit LocalSshd(const fs::path& dir, std::string extra_config = "") : dir_(dir), extra_(std::move(extra_config)) {}
  ~LocalSshd() {
    if (proc_) {
      proc_->signal(SIGTERM);
      proc_->wait(5s);
    }
  }

  // "" when listening, else why not (one line).
  std::string start() {
    const std::string sshd = find_tool({"/usr/sbin/sshd"}), keygen = find_tool({"ssh-keygen"});
    if (sshd.empty()) return "sshd not found: install openssh-server (controller/deploy/install-deps)";
    if (keygen.empty() || find_tool({"ssh"}).empty() || find_tool({"scp"}).empty())
      return "ssh, scp or ssh-keygen not found: install openssh-client (controller/deploy/install-deps)";
    for (const char* key : {"host_key", "client_key", "other_key"}) {
      const auto r = run(keygen, {"-q", "-t", "ed25519", "-N", "", "-C", "darwin-deploy-test", "-f", (dir_ / key).string()}, dir_, "keygen");
      if (r.exit_code != 0) return "ssh-keygen failed: " + r.err;
    }
    fs::copy_file(dir_ / "client_key.pub", dir_ / "authorized_keys");
    const std::string sftp = find_tool({"/usr/lib/openssh/sftp-server", "/usr/libexec/openssh/sftp-server"});
    bool namespace_run = false;
    if (is_root() && !fs::is_directory("/run/sshd")) {
      // A private /run if mount namespaces are allowed; otherwise the directory sshd's own service
      // would create (the only thing made outside the scratch directory, and only on such machines).
      namespace_run = run("/usr/bin/unshare", {"-m", "--propagation", "private", "/bin/true"}, dir_, "unshare-probe").exit_code == 0;
      if (!namespace_run) {
        std::error_code ec;
        fs::create_directory("/run/sshd", ec);
        if (ec) return "sshd needs /run/sshd and it cannot be created: " + ec.message();
        fs::permissions("/run/sshd", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                         fs::perms::others_read | fs::perms::others_exec);
        std::printf("[deploy] no mount namespaces here: created /run/sshd for sshd\n");
      }
    }
    std::string last_error;
    for (int attempt = 0; attempt < 3; ++attempt) {
      port_ = free_port();
      std::ofstream(dir_ / "sshd_config") << "Port " << port_ << "\nListenAddress 127.0.0.1\n"
                                          << "HostKey " << (dir_ / "host_key").string() << "\nPidFile none\n"
                                          << "AuthorizedKeysFile " << (dir_ / "authorized_keys").string() << "\n"
                                          << "PubkeyAuthentication yes\nPasswordAuthentication no\n"
                                          << "KbdInteractiveAuthentication no\nPermitRootLogin prohibit-password\n"
                                          << "StrictModes no\nUsePAM no\nUseDNS no\n"
                                          << (sftp.empty() ? "" : "Subsystem sftp " + sftp + "\n") << extra_;
      const std::string cmd = sshd + " -D -e -f " + (dir_ / "sshd_config").string();
      if (namespace_run)
        proc_ = std::make_unique<ChildProcess>(
            "/usr/bin/unshare", std::vector<std::string>{"-m", "--propagation", "private", "/bin/sh", "-c",
                                                         "mount -t tmpfs -o mode=755 darwin-deploy-test /run && mkdir -m 755 /run/sshd && exec " + cmd},
            dir_, "sshd");
      else
        proc_ = std::make_unique<ChildProcess>(sshd, std::vector<std::string>{"-D", "-e", "-f", (dir_ / "sshd_config").string()}, dir_, "sshd");
      if (!proc_->ok()) return proc_->error();
      const auto end = std::chrono::steady_clock::now() + 10s;
      while (std::chrono::steady_clock::now() < end && proc_->running() &&
             proc_->stderr_text().find("Server listening") == std::string::npos)
        std::this_thread::sleep_for(20ms);
      if (proc_->running() && proc_->stderr_text().find("Server listening") != std::string::npos) break;
      last_error = lines_of(proc_->stderr_text()).empty() ? "no output" : lines_of(proc_->stderr_text()).back();
      proc_->signal(SIGKILL);
      proc_->wait(2s);
      proc_.reset();
    }
    if (!proc_) return "sshd did not start: " + last_error;
    // The client trusts exactly this host key and reads no ~/.ssh/config.
    std::string pub = slurp(dir_ / "host_key.pub");
    pub = pub.substr(0, pub.rfind(' '));
    std::ofstream(dir_ / "known_hosts") << "[127.0.0.1]:" << port_ << " " << pub << "\n";
    std::ofstream(dir_ / "ssh_config") << "Host *\n  UserKnownHostsFile " << (dir_ / "known_hosts").string()
                                       << "\n  GlobalKnownHostsFile /dev/null\n  StrictHostKeyChecking yes\n";
    return "";
  }

  int port() const { return port_; }
  std::string log() const { return proc_ ? proc_->stderr_text() : ""; }
  // darwin-deploy's ssh options for this server, with key `key`.
  std::vector<std::string> ssh_args(const std::string& key = "client_key") const {
    return {"--user", user_name(), "--port", std::to_string(port_), "--identity", (dir_ / key).string(), "--ssh-config",
            (dir_ / "ssh_config").string()};
  }

 private:
  fs::path dir_;
  std::string extra_;
  int port_ = -1;
  std::unique_ptr<ChildProcess> proc_;
};

Run deploy(const std::vector<std::string>& args, const fs::path& dir, const std::string& tag = "deploy") {
  std::vector<std::string> all{"--no-build", "--build-dir", kBuild.string()};
  all.insert(all.end(), args.begin(), args.end());
  return run(kDeploy, all, dir, tag, 300s);
}

// Exactly one line on stderr, of the form "darwin-deploy: error: ...<what>...".
void expect_one_error_line(const Run& r, const std::string& what) {
  const auto l = lines_of(r.err);
  ASSERT_EQ(l.size(), 1u) << "stderr:\n" << r.err;
  EXPECT_EQ(l[0].rfind("darwin-deploy: error: ", 0), 0u) << l[0];
  EXPECT_NE(l[0].find(what), std::string::npos) << l[0];
}

std::set<std::string> tree(const fs::path& root) {
  std::set<std::string> out;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it)
    if (!it->is_directory() || it->is_symlink()) out.insert(it->path().lexically_relative(root).string());  // not fs::relative: it follows links
  return out;
}

}  // namespace

// ---- the static build -------------------------------------------------------------------------------

TEST(StaticBuild, FileReportsStatic32BitIntel80386Executables) {
  const std::string file = find_tool({"file"});
  ASSERT_FALSE(file.empty()) << "`file` not found: install it (controller/deploy/install-deps)";
  Scratch s("file");
  for (const auto& exe : {kStaticWalk, kStaticDxl}) {
    ASSERT_TRUE(fs::exists(exe)) << exe << " missing: the ctest fixture deploy_i686_build builds it";
    const auto r = run(file, {"-b", exe.string()}, s.dir, "file");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::printf("[deploy] %s: %s", exe.filename().c_str(), r.out.c_str());
    EXPECT_NE(r.out.find("ELF 32-bit LSB executable, Intel 80386"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("statically linked"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("dynamically linked"), std::string::npos) << r.out;
  }
}

TEST(StaticBuild, RunsUnderQemuEmulatingAnAtom) {
  const std::string qemu = find_tool({"qemu-i386"});
  ASSERT_FALSE(qemu.empty()) << "qemu-i386 not found: install qemu-user (controller/deploy/install-deps)";
  Scratch s("qemu");
  const auto gains = run(qemu, {"-cpu", "n270", kStaticWalk.string(), "--config", DARWIN_ASSETS_DIR "/controller/default.yaml", "--print-gains"},
                         s.dir, "gains");
  EXPECT_EQ(gains.exit_code, 0) << gains.err;
  EXPECT_NE(gains.out.find("DARE"), std::string::npos) << gains.out;
  // The same gains as the native (amd64, SSE) build, to the printed digits, with x87 arithmetic.
  const auto native = run(DARWIN_WALK_EXE, {"--config", DARWIN_ASSETS_DIR "/controller/default.yaml", "--print-gains"}, s.dir, "native");
  ASSERT_EQ(native.exit_code, 0) << native.err;
  const auto head = [](const std::string& text) {
    const auto l = lines_of(text);
    return std::vector<std::string>(l.begin(), l.begin() + std::min<std::size_t>(5, l.size()));
  };
  EXPECT_EQ(head(gains.out), head(native.out));
  const auto help = run(qemu, {"-cpu", "n270", kStaticDxl.string(), "--help"}, s.dir, "dxl");
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("scan"), std::string::npos) << help.out;
  // A port problem is reported as on amd64: exit 3, one line.
  const auto port = run(qemu, {"-cpu", "n270", kStaticDxl.string(), "--port", (s.dir / "no-such-port").string(), "scan"}, s.dir, "port");
  EXPECT_EQ(port.exit_code, 3);
  EXPECT_EQ(lines_of(port.err).size(), 1u) << port.err;
}

// ---- the static darwin-walk, emulated, walks the simulated robot -------------------------------------

TEST(QemuWalk, StaticDarwinWalkWalksForwardTenSecondsWithoutFalling) {
  const std::string qemu = find_tool({"qemu-i386"});
  ASSERT_FALSE(qemu.empty()) << "qemu-i386 not found: install qemu-user (controller/deploy/install-deps)";
  Scratch s("walk");
  const fs::path wrapper = s.dir / "darwin-walk-qemu";
  std::ofstream(wrapper) << "#!/bin/sh\nexec " << qemu << " -cpu n270 " << kStaticWalk.string() << " \"$@\"\n";
  fs::permissions(wrapper, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  darwin::experiment::PairRunSpec spec;
  spec.sim_exe = DARWIN_SIM_EXE;
  spec.walk_exe = wrapper.string();
  spec.dir = s.dir / "run";
  // Lockstep: a long reply deadline changes nothing in the simulation, it only keeps an emulated
  // controller on a loaded machine from turning a late reply into a missed period.
  spec.walk_args = {"--walk", "0.1,0,0@10", "--timeout-margin-ms", "200"};
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = darwin::experiment::run_pair(spec);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.completed) << r.error << "\n" << r.walk_stderr << r.sim_stderr;
  const auto p = darwin::experiment::progress(r.truth);
  const bool fell = darwin::experiment::fell(r.truth);
  std::printf("[deploy] static i686 darwin-walk under qemu-i386 -cpu n270: forward %.3f m, left %.3f m, heading %+.3f rad, "
              "fell %s, exit %d, wall time %.1f s\n%s",
              p.forward, p.left, p.heading, fell ? "yes" : "no", r.walk_exit, wall, r.walk_stdout.c_str());
  EXPECT_EQ(r.walk_exit, 0) << r.walk_stderr;
  EXPECT_FALSE(fell) << "the robot fell (ground truth)";
  EXPECT_NEAR(p.forward, 1.0, 0.3);
  EXPECT_LT(std::abs(p.left), 0.3) << "drifted sideways";
}

// ---- darwin-deploy -----------------------------------------------------------------------------------

namespace {

const std::vector<std::string> kInstalledFiles = {
    "etc/default/darwin-walk",
    "etc/init.d/darwin-walk",
    "etc/systemd/system/darwin-walk.service",
    "etc/udev/rules.d/99-darwin-cm730.rules",
    "opt/darwin-walk/bin/darwin-walk",
    "opt/darwin-walk/bin/dxl",
    "opt/darwin-walk/share/BUILD-INFO",
    "opt/darwin-walk/share/controller/README.md",
    "opt/darwin-walk/share/controller/default.yaml",
    "usr/local/bin/darwin-walk",
    "usr/local/bin/dxl",
};
const std::vector<std::string> kBootLinks = {
    "etc/systemd/system/multi-user.target.wants/darwin-walk.service",
    "etc/rc0.d/K20darwin-walk", "etc/rc1.d/K20darwin-walk", "etc/rc2.d/S20darwin-walk", "etc/rc3.d/S20darwin-walk",
    "etc/rc4.d/S20darwin-walk", "etc/rc5.d/S20darwin-walk", "etc/rc6.d/K20darwin-walk",
};

unsigned mode_of(const fs::path& p) {
  struct stat st {};
  ::lstat(p.c_str(), &st);
  return st.st_mode & 07777;
}

// The udev rule syntax: comma-separated KEY[{attr}]OP"value" pairs; match keys only with == / !=,
// assignment keys only with = += -= :=; only the keys this rule needs (and old udev knows, but TAG).
std::string udev_syntax_error(const std::string& text) {
  static const std::set<std::string> match_keys{"ACTION", "SUBSYSTEM", "SUBSYSTEMS", "KERNEL", "KERNELS", "DRIVER", "DRIVERS", "ATTRS", "ENV"};
  static const std::set<std::string> assign_keys{"SYMLINK", "GROUP", "MODE", "OWNER", "TAG", "RUN", "ENV"};
  static const std::regex pair(R"re(^\s*([A-Z]+)(\{[A-Za-z0-9_/.-]+\})?\s*(==|!=|\+=|-=|:=|=)\s*"([^"]*)"\s*$)re");
  int n = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    std::stringstream ss(line);
    bool any_match = false, any_assign = false;
    for (std::string item; std::getline(ss, item, ',');) {
      std::smatch m;
      if (!std::regex_match(item, m, pair)) return "line " + std::to_string(n) + ": not KEY OP \"value\": " + item;
      const std::string key = m[1], op = m[3];
      const bool is_match = op == "==" || op == "!=";
      if (key == "ATTR") {
        (is_match ? any_match : any_assign) = true;
        continue;
      }
      if (is_match ? !match_keys.count(key) : !assign_keys.count(key))
        return "line " + std::to_string(n) + ": " + key + " cannot be used with " + op;
      if ((key == "ATTRS" || key == "ENV") != m[2].matched) return "line " + std::to_string(n) + ": " + key + " attribute braces";
      (is_match ? any_match : any_assign) = true;
    }
    if (!any_match || !any_assign) return "line " + std::to_string(n) + ": a rule needs a match and an assignment";
  }
  return "";
}

// Validators of one install root (the tools must be there: a missing one is a failure, not a skip).
void validate_install(const fs::path& root, const fs::path& scratch) {
  // systemd-analyze verify, the robot's view: --root at a copy of the install root with this
  // machine's systemd units beside it (the default dependencies need sysinit.target etc.).
  const std::string analyze = find_tool({"systemd-analyze"});
  ASSERT_FALSE(analyze.empty()) << "systemd-analyze not found: install systemd (controller/deploy/install-deps)";
  const fs::path vroot = scratch / "verify-root";
  fs::copy(root, vroot, fs::copy_options::recursive | fs::copy_options::copy_symlinks);
  for (const fs::path units : {"/usr/lib/systemd/system", "/lib/systemd/system"})
    if (fs::is_directory(units)) {
      fs::create_directories((vroot / units.relative_path()).parent_path());
      fs::copy(units, vroot / units.relative_path(), fs::copy_options::recursive | fs::copy_options::copy_symlinks);
      break;
    }
  const auto v = run(analyze, {"verify", "--root=" + vroot.string(), "/etc/systemd/system/darwin-walk.service"}, scratch, "verify");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_TRUE(lines_of(v.err).empty() && lines_of(v.out).empty()) << "systemd-analyze verify:\n" << v.out << v.err;

  // The udev rule: the syntax check here; udev's own parser in Udev.UdevadmTestReadsTheRuleWithoutComplaint.
  const fs::path rule = root / "etc/udev/rules.d/99-darwin-cm730.rules";
  const std::string text = slurp(rule);
  EXPECT_EQ(udev_syntax_error(text), "");
  EXPECT_NE(text.find(R"(ATTRS{idVendor}=="0403", ATTRS{idProduct}=="6001", SYMLINK+="cm730")"), std::string::npos);
  EXPECT_NE(text.find(R"(SUBSYSTEM=="usb-serial", DRIVER=="ftdi_sio", ATTRS{idVendor}=="0403", ATTRS{idProduct}=="6001", ATTR{latency_timer}="1")"),
            std::string::npos);
  EXPECT_EQ(text, slurp(DARWIN_DEPLOY_DIR "/99-darwin-cm730.rules")) << "the installed rule is not the one udevadm test checks";

  // The init script: POSIX sh syntax, LSB header, the installed paths.
  const fs::path init = root / "etc/init.d/darwin-walk";
  const auto n = run("/bin/sh", {"-n", init.string()}, scratch, "sh-n");
  EXPECT_EQ(n.exit_code, 0) << n.err;
  const std::string script = slurp(init);
  for (const char* want : {"### BEGIN INIT INFO", "# Provides:          darwin-walk", "# Default-Start:     2 3 4 5", "### END INIT INFO",
                           "DAEMON=/opt/darwin-walk/bin/darwin-walk", "CONFIG=/opt/darwin-walk/share/controller/default.yaml", "PORT=/dev/cm730"})
    EXPECT_NE(script.find(want), std::string::npos) << want;
}

}  // namespace

// udev's own parser on the rule darwin-deploy installs (installed byte for byte, checked above).
// udevadm test also writes (device-node permissions, /dev/char links, /run/udev), so it runs in a
// private mount namespace with its own /dev and /run, /sys read-only and the rule's directory bound
// over /etc/udev/rules.d.
TEST(Udev, UdevadmTestReadsTheRuleWithoutComplaint) {
  Scratch s("udevadm");
  const fs::path rules = s.dir / "rules.d";
  fs::create_directories(rules);
  fs::copy_file(DARWIN_DEPLOY_DIR "/99-darwin-cm730.rules", rules / "99-darwin-cm730.rules");
  const std::string udevadm = find_tool({"udevadm"});
  ASSERT_FALSE(udevadm.empty()) << "udevadm not found: install udev (controller/deploy/install-deps)";
  const std::string unshare = find_tool({"unshare"});
  ASSERT_FALSE(unshare.empty()) << "unshare not found (util-linux)";
  std::string device = "/sys/class/tty/tty";
  for (const char* d : {"/sys/class/tty/tty", "/sys/class/tty/console", "/sys/class/tty/ptmx", "/sys/class/mem/null"})
    if (fs::exists(d)) {
      device = d;
      break;
    }
  std::vector<std::string> ns{"-m", "--propagation", "private"};
  if (!is_root()) ns.insert(ns.begin(), "-r");
  ns.insert(ns.end(), {"/bin/sh", "-c",
                       "mount -t tmpfs darwin-deploy-test /dev && mount -t tmpfs darwin-deploy-test /run && "
                       "mount -o remount,bind,ro /sys && mount --bind " + rules.string() + " /etc/udev/rules.d && exec " +
                           udevadm + " test --action=add " + device});
  const auto u = run(unshare, ns, s.dir, "udevadm");
  ASSERT_EQ(u.exit_code, 0) << "udevadm test in a private mount namespace failed (it needs root or user namespaces, "
                               "and mount namespaces allowed):\n" << u.err;
  const std::string log = u.out + u.err;
  EXPECT_NE(log.find("Reading rules file: /etc/udev/rules.d/99-darwin-cm730.rules"), std::string::npos) << log;
  for (const auto& l : lines_of(log))
    EXPECT_EQ(l.find("/etc/udev/rules.d/99-darwin-cm730.rules:"), std::string::npos) << "udev: " << l;
}

TEST(Deploy, InstallsIntoAScratchRootOverSshAndTheFilesPassTheirValidators) {
  Scratch s("install");
  LocalSshd sshd(s.dir);
  const auto why = sshd.start();
  ASSERT_EQ(why, "") << why;
  const fs::path root = s.dir / "robot-root";
  auto args = sshd.ssh_args();
  args.insert(args.end(), {"--target-dir", root.string(), "--enable", "127.0.0.1"});
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = deploy(args, s.dir);
  std::printf("[deploy] darwin-deploy over ssh to 127.0.0.1:%d: exit %d in %.1f s\n", sshd.port(), r.exit_code,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << "\nsshd:\n" << sshd.log();

  // Exactly the expected files and links, nothing left from the staging directory.
  std::set<std::string> want(kInstalledFiles.begin(), kInstalledFiles.end());
  want.insert(kBootLinks.begin(), kBootLinks.end());
  EXPECT_EQ(tree(root), want);
  for (const auto& f : kInstalledFiles) {
    if (f.rfind("usr/local/bin/", 0) == 0) continue;
    const bool exec = f.find("/bin/") != std::string::npos || f.rfind("etc/init.d/", 0) == 0;
    EXPECT_EQ(mode_of(root / f), exec ? 0755u : 0644u) << f;
  }
  EXPECT_EQ(slurp(root / "opt/darwin-walk/bin/darwin-walk"), slurp(kStaticWalk)) << "installed darwin-walk differs from the build";
  EXPECT_EQ(slurp(root / "opt/darwin-walk/bin/dxl"), slurp(kStaticDxl));
  EXPECT_EQ(slurp(root / "opt/darwin-walk/share/controller/default.yaml"), slurp(DARWIN_ASSETS_DIR "/controller/default.yaml"));
  EXPECT_EQ(fs::read_symlink(root / "usr/local/bin/darwin-walk"), "/opt/darwin-walk/bin/darwin-walk");
  EXPECT_EQ(fs::read_symlink(root / kBootLinks[0]), "/etc/systemd/system/darwin-walk.service");
  EXPECT_EQ(fs::read_symlink(root / "etc/rc2.d/S20darwin-walk"), "../init.d/darwin-walk");
  EXPECT_TRUE(fs::exists(root / "etc/rc2.d/S20darwin-walk")) << "the rc link does not resolve inside the root";
  const std::string unit = slurp(root / "etc/systemd/system/darwin-walk.service");
  EXPECT_NE(unit.find("ExecStart=/opt/darwin-walk/bin/darwin-walk --port /dev/cm730 --config /opt/darwin-walk/share/controller/default.yaml $DARWIN_WALK_ARGS"),
            std::string::npos)
      << unit;
  validate_install(root, s.dir);

  // The installed program with the installed configuration runs (emulated Atom).
  const std::string qemu = find_tool({"qemu-i386"});
  ASSERT_FALSE(qemu.empty()) << "qemu-i386 not found: install qemu-user (controller/deploy/install-deps)";
  const auto gains = run(qemu, {"-cpu", "n270", (root / "opt/darwin-walk/bin/darwin-walk").string(), "--config",
                                (root / "opt/darwin-walk/share/controller/default.yaml").string(), "--print-gains"},
                         s.dir, "installed");
  EXPECT_EQ(gains.exit_code, 0) << gains.err;

  // Deploying again: --walk-args replaces /etc/default/darwin-walk; without it an edited one stays.
  auto again = sshd.ssh_args();
  again.insert(again.end(), {"--target-dir", root.string(), "--walk-args", "--walk 0.1,0,0@10 --balance fuzzy", "127.0.0.1"});
  const auto r2 = deploy(again, s.dir, "deploy2");
  ASSERT_EQ(r2.exit_code, 0) << r2.out << r2.err;
  EXPECT_NE(slurp(root / "etc/default/darwin-walk").find("DARWIN_WALK_ARGS=\"--walk 0.1,0,0@10 --balance fuzzy\""), std::string::npos);
  std::ofstream(root / "etc/default/darwin-walk", std::ios::app) << "# edited on the robot\n";
  auto third = sshd.ssh_args();
  third.insert(third.end(), {"--target-dir", root.string(), "127.0.0.1"});
  const auto r3 = deploy(third, s.dir, "deploy3");
  ASSERT_EQ(r3.exit_code, 0) << r3.out << r3.err;
  EXPECT_NE(slurp(root / "etc/default/darwin-walk").find("# edited on the robot"), std::string::npos);
  EXPECT_EQ(tree(root), want) << "a redeploy changed the set of files";
}

TEST(Deploy, DryRunPrintsEveryActionAndDoesNone) {
  Scratch s("dry");
  const fs::path root = s.dir / "robot-root";
  // Nothing listens on this port: a dry run must not connect at all.
  const auto r = deploy({"--dry-run", "--port", std::to_string(free_port()), "--target-dir", root.string(), "--enable", "127.0.0.1"}, s.dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_FALSE(fs::exists(root)) << "a dry run created the install root";
  for (const char* want : {"+ ssh ", "+ scp ", "install.sh --root " , "install: install -m 755 opt/darwin-walk/bin/darwin-walk -> ",
                           "install: install -m 644 etc/udev/rules.d/99-darwin-cm730.rules -> ",
                           "install: ln -sfn /etc/systemd/system/darwin-walk.service ", "---- etc/systemd/system/darwin-walk.service",
                           "ExecStart=/opt/darwin-walk/bin/darwin-walk", "dry run: nothing was built, copied or installed"})
    EXPECT_NE(r.out.find(want), std::string::npos) << "missing: " << want << "\n" << r.out;
  // On the install root / the live steps are listed too.
  const auto live = deploy({"--dry-run", "--port", std::to_string(free_port()), "--enable", "--start", "127.0.0.1"}, s.dir, "live");
  ASSERT_EQ(live.exit_code, 0) << live.out << live.err;
  for (const char* want : {"udevadm control --reload-rules", "udevadm trigger --action=add", "systemctl enable darwin-walk.service",
                           "update-rc.d darwin-walk defaults", "systemctl restart darwin-walk.service", "/etc/init.d/darwin-walk restart"})
    EXPECT_NE(live.out.find(want), std::string::npos) << "missing: " << want << "\n" << live.out;
}

TEST(Deploy, UnreachableHostIsOneErrorLine) {
  Scratch s("unreachable");
  std::ofstream(s.dir / "key") << "not used\n";
  const auto r = deploy({"--port", std::to_string(free_port()), "--identity", (s.dir / "key").string(), "--target-dir",
                         (s.dir / "root").string(), "127.0.0.1"},
                        s.dir);
  EXPECT_EQ(r.exit_code, 4);
  expect_one_error_line(r, "cannot reach");
  EXPECT_FALSE(fs::exists(s.dir / "root"));
}

TEST(Deploy, MissingKeyIsOneErrorLine) {
  Scratch s("nokey");
  const auto r = deploy({"--identity", (s.dir / "no-such-key").string(), "--target-dir", (s.dir / "root").string(), "127.0.0.1"}, s.dir);
  EXPECT_EQ(r.exit_code, 4);
  expect_one_error_line(r, "no ssh key");
}

TEST(Deploy, RefusedKeyIsOneErrorLine) {
  Scratch s("refused");
  LocalSshd sshd(s.dir);
  const auto why = sshd.start();
  ASSERT_EQ(why, "") << why;
  auto args = sshd.ssh_args("other_key");  // generated, never authorised
  args.insert(args.end(), {"--target-dir", (s.dir / "root").string(), "127.0.0.1"});
  const auto r = deploy(args, s.dir);
  EXPECT_EQ(r.exit_code, 4);
  expect_one_error_line(r, "refused the ssh key");
  EXPECT_FALSE(fs::exists(s.dir / "root"));
}

// The robot check before anything is copied: the session's uname is a script that answers like an
// old Ubuntu (Linux 2.6.31) or an ARM board; darwin-deploy refuses with exit 5, one line, and leaves
// no staging directory.
TEST(Deploy, RefusesARobotTheBinariesCannotRunOn) {
  struct Case {
    std::string machine, kernel, what;
  };
  for (const Case& c : {Case{"i686", "2.6.31-20-generic", "need Linux 3.2 or newer"},
                        Case{"armv7l", "5.10.0", "is an armv7l machine, not x86"}}) {
    SCOPED_TRACE(c.machine + " " + c.kernel);
    Scratch s("robotcheck");
    fs::create_directories(s.dir / "fakebin");
    std::ofstream(s.dir / "fakebin/uname") << "#!/bin/sh\ncase \"$1\" in -m) echo " << c.machine << ";; -r) echo " << c.kernel
                                           << ";; *) echo Linux;; esac\n";
    fs::permissions(s.dir / "fakebin/uname", fs::perms::owner_all);
    LocalSshd sshd(s.dir, "SetEnv PATH=" + (s.dir / "fakebin").string() + ":/usr/bin:/bin\n");
    const auto why = sshd.start();
    ASSERT_EQ(why, "") << why;
    auto args = sshd.ssh_args();
    args.insert(args.end(), {"--target-dir", (s.dir / "root").string(), "127.0.0.1"});
    const auto r = deploy(args, s.dir);
    EXPECT_EQ(r.exit_code, 5) << r.out << r.err;
    expect_one_error_line(r, c.what);
    EXPECT_TRUE(!fs::exists(s.dir / "root") || fs::is_empty(s.dir / "root")) << "the staging directory was left behind";
  }
}

TEST(Deploy, MissingBuildToolsIsOneErrorLine) {
  Scratch s("tools");
  const auto r = run("/usr/bin/env", {"DARWIN_I686_CXX=/nonexistent/g++", kDeploy, "--build-only", "--build-dir", (s.dir / "build").string()},
                     s.dir, "tools");
  EXPECT_EQ(r.exit_code, 3);
  expect_one_error_line(r, "missing build tools: /nonexistent/g++");
  EXPECT_NE(r.err.find("install-deps"), std::string::npos) << "the error should say how to install them";
  EXPECT_FALSE(fs::exists(s.dir / "build")) << "nothing is configured when the tools are missing";
}

TEST(Deploy, BadArgumentsAreOneErrorLine) {
  Scratch s("args");
  struct Case {
    std::vector<std::string> args;
    std::string what;
  };
  const std::vector<Case> cases{
      {{}, "no HOST given"},
      {{"--port", "ssh", "robot"}, "--port 'ssh' is not a port number"},
      {{"--port", "70000", "robot"}, "is not a port number"},
      {{"--target-dir", "relative/dir", "robot"}, "--target-dir 'relative/dir' must be an absolute path"},
      {{"--config", (s.dir / "missing.yaml").string(), "robot"}, "no such file"},
      {{"--walk-args", "--walk 0.1,0,0@10; rm -rf /", "robot"}, "--walk-args must not contain"},
      {{"--target-dir", "/tmp/x", "--start", "robot"}, "--start needs the install root /"},
      {{"--frobnicate", "robot"}, "unknown option --frobnicate"},
      {{"robot", "other"}, "one HOST only"},
      {{"--user", "a b", "robot"}, "is not a user name"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const auto r = deploy(c.args, s.dir);
    EXPECT_EQ(r.exit_code, 2);
    expect_one_error_line(r, c.what);
  }
}

TEST(Deploy, InstallerTemplatesAreValidAsShipped) {
  // The files as they are in the repository (before any deployment): rule syntax and the scripts.
  EXPECT_EQ(udev_syntax_error(slurp(DARWIN_DEPLOY_DIR "/99-darwin-cm730.rules")), "");
  // The syntax check itself rejects what udev would drop.
  EXPECT_NE(udev_syntax_error("SUBSYSTEM==\"tty\", SYMLINK==\"cm730\"\n"), "");
  EXPECT_NE(udev_syntax_error("SUBSYSTEM==\"tty\", FOO=\"1\"\n"), "");
  EXPECT_NE(udev_syntax_error("SUBSYSTEM==\"tty\" SYMLINK+=\"cm730\"\n"), "");
  EXPECT_NE(udev_syntax_error("ATTRS==\"0403\", SYMLINK+=\"cm730\"\n"), "");
  Scratch s("templates");
  for (const char* script : {"/install.sh", "/darwin-walk.init.in"}) {
    const auto r = run("/bin/sh", {"-n", std::string(DARWIN_DEPLOY_DIR) + script}, s.dir, "sh-n");
    EXPECT_EQ(r.exit_code, 0) << script << ": " << r.err;
  }
  const auto b = run("/bin/bash", {"-n", kDeploy}, s.dir, "bash-n");
  EXPECT_EQ(b.exit_code, 0) << b.err;
}
