// docs/protocol.md is generated from the code; this test fails while the checked-in file and
// the generator's output differ, so the specification cannot drift from the catalogue.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "spec.hpp"

namespace headlink {
namespace {

TEST(Spec, DocsMatchTheCatalogue) {
  const std::filesystem::path path =
      std::filesystem::path(VERGENCE_SOURCE_DIR) / "docs/protocol.md";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path << " is missing: run headlink-spec --output docs/protocol.md";
  std::stringstream s;
  s << in.rdbuf();
  const std::string generated = spec::generate();
  if (s.str() != generated) {
    // Name the first differing line so the failure says what drifted.
    std::istringstream a(s.str());
    std::istringstream b(generated);
    std::string la;
    std::string lb;
    int line = 0;
    while (true) {
      ++line;
      const bool ha = static_cast<bool>(std::getline(a, la));
      const bool hb = static_cast<bool>(std::getline(b, lb));
      if (!ha && !hb) break;
      if (la != lb || ha != hb) {
        ADD_FAILURE() << "docs/protocol.md differs from the code at line " << line
                      << ":\n  file: " << la << "\n  code: " << lb
                      << "\nRegenerate with headlink-spec --output docs/protocol.md";
        break;
      }
    }
  }
}

TEST(Spec, NamesEveryMessageAndField) {
  const std::string text = spec::generate();
  []<class... Ms>(MessageList<Ms...>, const std::string& t) {
    (
        [&] {
          EXPECT_NE(t.find(std::string("### 0x")), std::string::npos);
          EXPECT_NE(t.find(std::string(Ms::kInfo.name)), std::string::npos) << Ms::kInfo.name;
          for_each_field<Ms>([&](const FieldInfo& f, const FieldShape&) {
            EXPECT_NE(t.find("`" + std::string(f.name) + "`"), std::string::npos)
                << Ms::kInfo.name << "." << f.name;
          });
        }(),
        ...);
  }(Catalogue{}, text);
  EXPECT_NE(text.find("100 ms"), std::string::npos) << "watchdog default";
  EXPECT_NE(text.find(vectors::hex32(kSchemaHash)), std::string::npos);
}

}  // namespace
}  // namespace headlink
