// Parameter handling: limits, suggestions, every supported type from YAML.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "graspflow/diagnostics.h"
#include "graspflow/params.h"
#include "graspflow/registry.h"
#include "graspflow/testing.h"

namespace graspflow::test {
namespace {

using ::testing::HasSubstr;

TEST(Limits, Describe) {
  EXPECT_EQ(Limits::range(0, 1).describe(), "[0, 1]");
  EXPECT_EQ(Limits::at_least(1).describe(), ">= 1");
  EXPECT_EQ(Limits::at_most(2.5).describe(), "<= 2.5");
  EXPECT_EQ(Limits::one_of({"a", "b"}).describe(), "one of {a, b}");
  EXPECT_EQ(Limits{}.describe(), "");
}

TEST(DidYouMean, PicksTheClosestCloseEnoughCandidate) {
  EXPECT_EQ(did_you_mean("facter", {"factor", "offset"}), "factor");
  EXPECT_EQ(did_you_mean("Factor", {"factor"}), "factor");
  EXPECT_EQ(did_you_mean("zzzzzz", {"factor", "offset"}), "");
  EXPECT_EQ(did_you_mean("x", {}), "");
}

// A node with one parameter of every supported type, to test the reader.
struct AllTypesPorts {
  Output<Scalar> out{"out"};
};
class AllTypesNode final : public Node, public WithPorts<AllTypesPorts> {
 public:
  struct Params {
    bool flag = false;
    int count = 1;
    std::int64_t big = 2;
    double ratio = 0.5;
    std::string name = "x";
    std::vector<double> list;
    std::vector<std::string> names;
    std::array<double, 3> gravity{0, 0, 9.81};
    void visit(ParamVisitor& v) {
      v.field("flag", flag, "a bool");
      v.field("count", count, "an int", Limits::range(0, 10));
      v.field("big", big, "an int64");
      v.field("ratio", ratio, "a double", Limits::range(0, 1));
      v.field("name", name, "a string", Limits::one_of({"x", "y"}));
      v.field("list", list, "doubles", Limits::at_least(0));
      v.field("names", names, "strings");
      v.field("gravity", gravity, "a 3-vector");
    }
  };
  static NodeSpec spec() {
    return NodeSpec("test_all_types", "test node").example(R"(- id: all
  type: test_all_types
  params: {flag: true, count: 3, names: [a, b], gravity: [0, 0, 1]})");
  }
  explicit AllTypesNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override {
    const double sum = p_.flag + p_.count + static_cast<double>(p_.big) + p_.ratio +
                       static_cast<double>(p_.name.size() + p_.list.size() + p_.names.size()) +
                       p_.gravity[0] + p_.gravity[1] + p_.gravity[2];
    ctx.put(kPorts.out, Scalar{sum});
  }

 private:
  Params p_;
};
GRASPFLOW_REGISTER_NODE(AllTypesNode);

TEST(ParamReader, ReadsEveryType) {
  testing::NodeHarness dut("test_all_types",
                           "{flag: true, count: 3, big: 5000000000, ratio: 0.25, name: y, "
                           "list: [1, 2.5], names: [a, b, c], gravity: [1, 2, 3]}");
  dut.run();
  EXPECT_DOUBLE_EQ(dut.output<Scalar>("out")->value,
                   1 + 3 + 5000000000.0 + 0.25 + 1 + 2 + 3 + 6);
}

TEST(ParamReader, DefaultsWhenAbsent) {
  testing::NodeHarness dut("test_all_types");
  dut.run();
  EXPECT_DOUBLE_EQ(dut.output<Scalar>("out")->value, 0 + 1 + 2 + 0.5 + 1 + 0 + 0 + 9.81);
}

std::string first_error(const std::string& params) {
  try {
    testing::NodeHarness dut("test_all_types", params);
  } catch (const GraphError& e) {
    return e.diagnostics().front().message;
  }
  return "";
}

TEST(ParamReader, RejectsWrongTypesAndRanges) {
  EXPECT_THAT(first_error("{flag: 2}"), HasSubstr("'flag' expects bool, got '2'"));
  EXPECT_THAT(first_error("{count: 1.5}"), HasSubstr("'count' expects int, got '1.5'"));
  EXPECT_THAT(first_error("{count: 11}"), HasSubstr("11 is out of range [0, 10]"));
  EXPECT_THAT(first_error("{count: 99999999999}"), HasSubstr("expects int"));
  EXPECT_THAT(first_error("{ratio: .nan}"), HasSubstr("expects double"));
  EXPECT_THAT(first_error("{name: z}"), HasSubstr("'z' is not one of {x, y}"));
  EXPECT_THAT(first_error("{list: [1, -1]}"), HasSubstr("-1 is out of range >= 0"));
  EXPECT_THAT(first_error("{list: 3}"), HasSubstr("expects [double]"));
  EXPECT_THAT(first_error("{gravity: [1, 2]}"), HasSubstr("expects [double x3]"));
  EXPECT_THAT(first_error("{names: {a: 1}}"), HasSubstr("got a mapping"));
}

}  // namespace
}  // namespace graspflow::test
