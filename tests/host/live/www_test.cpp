// The dashboard's files as the live server serves them over HTTP (ServerOptions::www_root):
// GET and HEAD of the files under the root, with their types; nothing outside it, however the
// request spells the way out (.., %2e%2e, symbolic links, absolute forms); other methods 405.
// Raw requests over a socket, so that the server sees them exactly as written here.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "vergence/live/server.hpp"

namespace vergence::live {
namespace {

namespace fs = std::filesystem;

// Sends `request`, returns all the server answers until it closes (or 5 s pass).
std::string raw_exchange(std::uint16_t port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return "connect failed";
  }
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  (void)::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

std::string get(std::uint16_t port, const std::string& target, const std::string& method = "GET") {
  return raw_exchange(port, method + " " + target + " HTTP/1.1\r\nHost: x\r\n\r\n");
}

std::string status_line(const std::string& response) {
  return response.substr(0, response.find("\r\n"));
}

std::string body_of(const std::string& response) {
  const auto at = response.find("\r\n\r\n");
  return at == std::string::npos ? std::string{} : response.substr(at + 4);
}

// A header's value, "" when absent (names as the server writes them).
std::string header(const std::string& response, const std::string& name) {
  const auto at = response.find("\r\n" + name + ": ");
  if (at == std::string::npos) return {};
  const auto start = at + name.size() + 4;
  return response.substr(start, response.find("\r\n", start) - start);
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream{p} << text;
}

// A root with a page, a script, a style sheet in a folder, a secret beside the root, a link
// from inside to the secret and a link inside that stays inside.
class Www : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() / ("vergence-www-" + std::to_string(::getpid()));
    fs::remove_all(base_);
    root_ = base_ / "www";
    write(root_ / "index.html", "<!doctype html><title>dashboard</title>");
    write(root_ / "app.js", "export const x = 1;\n");
    write(root_ / "cdr.mjs", "export const y = 2;\n");
    write(root_ / "css" / "style.css", "body { margin: 0 }\n");
    write(root_ / "icon.svg", "<svg xmlns='http://www.w3.org/2000/svg'/>");
    write(base_ / "secret.txt", "the secret");
    fs::create_symlink(base_ / "secret.txt", root_ / "escape.txt");
    fs::create_symlink(root_ / "app.js", root_ / "alias.js");
    fs::create_directories(root_ / "empty");
  }
  void TearDown() override { fs::remove_all(base_); }

  ServerOptions options() const {
    ServerOptions o;
    o.port = 0;
    o.www_root = root_;
    return o;
  }

  fs::path base_;
  fs::path root_;
};

TEST_F(Www, GetAndHeadServeTheRootsFilesWithTheirTypes) {
  Server server{options()};
  const std::string page = get(server.port(), "/");
  EXPECT_EQ(status_line(page), "HTTP/1.1 200 OK") << page;
  EXPECT_EQ(header(page, "Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(body_of(page), "<!doctype html><title>dashboard</title>");
  EXPECT_EQ(body_of(get(server.port(), "/index.html")), body_of(page));
  EXPECT_EQ(body_of(get(server.port(), "/?reconnect=1")), body_of(page)) << "a query is ignored";

  const std::string head = get(server.port(), "/", "HEAD");
  EXPECT_EQ(status_line(head), "HTTP/1.1 200 OK") << head;
  EXPECT_EQ(header(head, "Content-Length"), std::to_string(body_of(page).size()));
  EXPECT_EQ(body_of(head), "") << "HEAD: the headers only";

  const std::string js = get(server.port(), "/app.js");
  EXPECT_EQ(header(js, "Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(body_of(js), "export const x = 1;\n");
  EXPECT_EQ(header(get(server.port(), "/cdr.mjs"), "Content-Type"),
            "text/javascript; charset=utf-8")
      << "a module script needs a JavaScript type";
  const std::string css = get(server.port(), "/css/style.css");
  EXPECT_EQ(header(css, "Content-Type"), "text/css; charset=utf-8");
  EXPECT_EQ(body_of(css), "body { margin: 0 }\n");
  EXPECT_EQ(header(get(server.port(), "/icon.svg"), "Content-Type"), "image/svg+xml");
  EXPECT_EQ(body_of(get(server.port(), "/%61pp.js")), "export const x = 1;\n") << "%XX decoded";
  EXPECT_EQ(body_of(get(server.port(), "/alias.js")), "export const x = 1;\n")
      << "a link that stays inside the root";
  EXPECT_EQ(server.stats().files_served, 10U);
}

TEST_F(Www, NothingOutsideTheRootAndNothingButRegularFilesIsServed) {
  Server server{options()};
  for (const char* target : {"/../secret.txt",
                             "/%2e%2e/secret.txt",
                             "/%2E%2E/secret.txt",
                             "/css/../../secret.txt",
                             "/css/%2e%2e/%2e%2e/secret.txt",
                             "/..%2fsecret.txt",
                             "/..%5csecret.txt",
                             "/./index.html",
                             "//etc/passwd",
                             "/etc/passwd",
                             "/escape.txt",
                             "/empty",
                             "/empty/",
                             "/css",
                             "/missing.js",
                             "/index.html%00.js",
                             "/%zz",
                             "/%2",
                             "http://x/index.html",
                             "*",
                             "index.html",
                             "/index.html/",
                             "/.."}) {
    SCOPED_TRACE(target);
    const std::string r = get(server.port(), target);
    EXPECT_EQ(status_line(r), "HTTP/1.1 404 Not Found") << r;
    EXPECT_EQ(r.find("the secret"), std::string::npos);
  }
  EXPECT_EQ(server.stats().files_served, 0U);
  // And the server goes on.
  EXPECT_EQ(status_line(get(server.port(), "/")), "HTTP/1.1 200 OK");
}

TEST_F(Www, OtherMethodsAre405) {
  Server server{options()};
  for (const char* method : {"POST", "PUT", "DELETE", "OPTIONS", "PATCH"}) {
    SCOPED_TRACE(method);
    const std::string r = get(server.port(), "/", method);
    EXPECT_EQ(status_line(r), "HTTP/1.1 405 Method Not Allowed") << r;
    EXPECT_EQ(header(r, "Allow"), "GET, HEAD");
  }
  // A body the server does not want, and garbage after a request line: closed or refused, and
  // the server goes on.
  (void)raw_exchange(server.port(), "POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\nhello");
  (void)raw_exchange(server.port(), "GET / HTTP/1.1\r\n\x01\x02\x03\r\n\r\n");
  (void)raw_exchange(server.port(), "GET " + std::string(20000, '/') + " HTTP/1.1\r\n\r\n");
  EXPECT_EQ(status_line(get(server.port(), "/")), "HTTP/1.1 200 OK");
}

TEST_F(Www, WithoutARootTheServerAnswersWithAPlainPageSayingWhatItIs) {
  ServerOptions o = options();
  o.www_root.clear();
  Server server{o};
  const std::string r = get(server.port(), "/");
  EXPECT_EQ(status_line(r), "HTTP/1.1 200 OK");
  EXPECT_EQ(header(r, "Content-Type"), "text/plain");
  EXPECT_NE(r.find("foxglove.websocket.v1"), std::string::npos);
  EXPECT_EQ(status_line(get(server.port(), "/app.js")), "HTTP/1.1 200 OK") << "the same page";
}

TEST(WwwRoot, TheEnvironmentNamesItElseTheInstalledOrTheSourceTreesFiles) {
  const char* before = std::getenv("VERGENCE_WWW_DIR");
  const std::string saved = before == nullptr ? "" : before;
  ::setenv("VERGENCE_WWW_DIR", "/opt/somewhere/www", 1);
  EXPECT_EQ(default_www_root(), fs::path{"/opt/somewhere/www"});
  ::unsetenv("VERGENCE_WWW_DIR");
  // This test is not installed: the source tree's files, the dashboard's page among them.
  const fs::path root = default_www_root();
  EXPECT_EQ(fs::canonical(root), fs::canonical(fs::path{VERGENCE_SOURCE_DIR} / "host/live/www"));
  EXPECT_TRUE(fs::is_regular_file(root / "index.html")) << root;
  if (before != nullptr) ::setenv("VERGENCE_WWW_DIR", saved.c_str(), 1);
}

TEST(WwwRoot, ResolveNamesOnlyRegularFilesUnderTheRoot) {
  EXPECT_TRUE(resolve_www_file({}, "/").empty()) << "no root";
  const fs::path root = fs::path{VERGENCE_SOURCE_DIR} / "host/live/www";
  EXPECT_EQ(resolve_www_file(root, "/"), fs::canonical(root / "index.html"));
  EXPECT_TRUE(resolve_www_file(root, "/../CMakeLists.txt").empty());
  EXPECT_TRUE(resolve_www_file(root, "/%2e%2e/CMakeLists.txt").empty());
  EXPECT_EQ(www_content_type("a/b.css"), "text/css; charset=utf-8");
  EXPECT_EQ(www_content_type("a/b.png"), "image/png");
  EXPECT_EQ(www_content_type("a/b"), "application/octet-stream");
}

}  // namespace
}  // namespace vergence::live
