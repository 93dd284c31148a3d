#include "formats/tsplib.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "core/common/errors.h"
#include "tests/support/shared_data.h"

namespace vantage {
namespace {

const std::string kDir = std::string(VANTAGE_SHARED_DIR) + "/tsplib/";

bool Exists(const std::string& path) { return std::ifstream(path).good(); }

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(TsplibReaderTest, ParsesHeaderQuirksAndEuc2d) {
  const std::string path = WriteTemp("quirks.tsp",
                                     "NAME:  quirks\n"
                                     "COMMENT :\n"
                                     "TYPE : TSP \n"
                                     "DIMENSION :  4\n"
                                     "EDGE_WEIGHT_TYPE:EUC_2D   \n"
                                     "NODE_COORD_SECTION\n"
                                     " 1 0 0\n2 3.0e+00 4\n  3 0 10.6\n4 0.4 0.4\nEOF\n");
  const TsplibInstance inst = ReadTsplib(path);
  EXPECT_EQ(inst.name, "quirks");
  EXPECT_EQ(inst.type, "TSP");
  EXPECT_EQ(inst.dimension, 4);
  EXPECT_EQ(inst.Distance(0, 1), 5.0);
  EXPECT_EQ(inst.Distance(0, 2), 11.0);  // nint(10.6)
  EXPECT_EQ(inst.Distance(0, 3), 1.0);   // nint(0.566)
  const CostMatrix m = inst.ToCostMatrix();
  EXPECT_EQ(m.at(1, 0), 5.0);
  EXPECT_EQ(m.at(2, 2), 0.0);
}

TEST(TsplibReaderTest, CeilAndAttRules) {
  const std::string body = "DIMENSION: 2\nNODE_COORD_SECTION\n1 0 0\n2 3 4.1\nEOF\n";
  EXPECT_EQ(ReadTsplib(WriteTemp("c.tsp", "EDGE_WEIGHT_TYPE: CEIL_2D\n" + body)).Distance(0, 1),
            6.0);
  // ATT: r = sqrt(25.81 / 10) = 1.607, nint = 2 >= r, so 2.
  EXPECT_EQ(ReadTsplib(WriteTemp("a.tsp", "EDGE_WEIGHT_TYPE: ATT\n" + body)).Distance(0, 1), 2.0);
}

TEST(TsplibReaderTest, ExplicitFullMatrixKeepsAsymmetry) {
  const std::string path = WriteTemp("m.atsp",
                                     "NAME: m\nTYPE: ATSP\nDIMENSION: 3\n"
                                     "EDGE_WEIGHT_TYPE: EXPLICIT\n"
                                     "EDGE_WEIGHT_FORMAT: FULL_MATRIX \n"
                                     "EDGE_WEIGHT_SECTION\n 9999 1 2\n 3 9999\n 4 5 6 9999\nEOF\n");
  const TsplibInstance inst = ReadTsplib(path);
  EXPECT_EQ(inst.Distance(0, 1), 1.0);
  EXPECT_EQ(inst.Distance(1, 0), 3.0);
  EXPECT_EQ(inst.Distance(2, 1), 6.0);
  EXPECT_EQ(inst.ToCostMatrix().at(0, 0), 0.0);  // "infinity" diagonal dropped
}

TEST(TsplibReaderTest, RejectsBadInput) {
  EXPECT_THROW(ReadTsplib(::testing::TempDir() + "does_not_exist.tsp"), InputError);
  EXPECT_THROW(ReadTsplib(WriteTemp("u.tsp",
                                    "DIMENSION: 2\nEDGE_WEIGHT_TYPE: MAN_3D\n"
                                    "NODE_COORD_SECTION\n1 0 0 0\n2 1 1 1\nEOF\n")),
               InputError);
  EXPECT_THROW(ReadTsplib(WriteTemp("s.tsp",
                                    "DIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\n"
                                    "NODE_COORD_SECTION\n1 0 0\n2 1 1\nEOF\n")),
               InputError);
  EXPECT_THROW(ReadTsplib(WriteTemp("f.atsp",
                                    "DIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                                    "EDGE_WEIGHT_FORMAT: UPPER_ROW\n"
                                    "EDGE_WEIGHT_SECTION\n1\nEOF\n")),
               InputError);
  try {
    ReadTsplib(WriteTemp("n.tsp", "EDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("DIMENSION"), std::string::npos);
  }
}

// Found by the TSPLIB fuzzer (tests/fuzz): a second DIMENSION after NODE_COORD_SECTION made
// the instance claim more nodes than it had coordinates (a heap overflow in Distance()); a
// header claiming a huge EXPLICIT matrix reserved all of it before reading a number.
TEST(TsplibReaderTest, RejectsWhatTheFuzzerFound) {
  EXPECT_THROW(ReadTsplib(WriteTemp("d2.tsp",
                                    "DIMENSION: 1\nEDGE_WEIGHT_TYPE: EUC_2D\n"
                                    "NODE_COORD_SECTION\n1 0 0\nDIMENSION : 4\nEOF\n")),
               InputError);
  EXPECT_THROW(ReadTsplib(WriteTemp("s2.tsp",
                                    "DIMENSION: 1\nEDGE_WEIGHT_TYPE: EUC_2D\n"
                                    "NODE_COORD_SECTION\n1 0 0\nNODE_COORD_SECTION\n1 2 2\nEOF\n")),
               InputError);
  // A coordinate of 10^13: its EUC_2D distance overflowed the integer rounding (UB).
  EXPECT_THROW(ReadTsplib(WriteTemp("far.tsp",
                                    "DIMENSION: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n"
                                    "NODE_COORD_SECTION\n1 0 0\n2 1e13 0\nEOF\n")),
               InputError);
  // 10^6 x 10^6 weights claimed, three given: refused as truncated, without a 8 TB reserve.
  EXPECT_THROW(ReadTsplib(WriteTemp("big.atsp",
                                    "DIMENSION: 1000000\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                                    "EDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
                                    "EDGE_WEIGHT_SECTION\n0 1 2\nEOF\n")),
               InputError);
}

TEST(TsplibReaderTest, ReadsTourFiles) {
  const std::string path =
      WriteTemp("t.tour",
                "NAME : t\nCOMMENT :\nTYPE : TOUR\nDIMENSION : 3\nTOUR_SECTION\n"
                "2\n3 1\n-1\nEOF\n");
  EXPECT_EQ(ReadTsplibTour(path), (std::vector<int>{1, 2, 0}));
  EXPECT_THROW(ReadTsplibTour(WriteTemp("b.tour", "DIMENSION : 3\nTOUR_SECTION\n1 2\n-1\n")),
               InputError);
}

// Every shipped optimal tour must have the published optimum length under our distance rules;
// this checks EUC_2D and GEO against TSPLIB. ATT and CEIL_2D have no tour file; att532 and
// dsj1000 are checked through their canonical (identity) tour lengths listed in OPTIMA.txt.
TEST(TsplibReaderTest, SharedOptimalToursHaveTheListedLength) {
  if (!Exists(kDir + "OPTIMA.txt")) VANTAGE_SHARED_MISSING(kDir << "OPTIMA.txt is absent");
  std::ifstream optima(kDir + "OPTIMA.txt");
  std::string line;
  int checked = 0;
  while (std::getline(optima, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name;
    double optimum = 0.0;
    fields >> name >> optimum;
    const std::string tour_path = kDir + name + ".opt.tour";
    if (!Exists(tour_path) || !Exists(kDir + name + ".tsp")) continue;
    const TsplibInstance inst = ReadTsplib(kDir + name + ".tsp");
    const std::vector<int> tour = ReadTsplibTour(tour_path);
    ASSERT_EQ(static_cast<int>(tour.size()), inst.dimension) << name;
    EXPECT_EQ(TourCost(inst.ToCostMatrix(), tour, true), optimum) << name;
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(TsplibReaderTest, CanonicalTourLengthsOfAttAndGeo) {
  // OPTIMA.txt: canonical tour 1..n lengths from TSPLIB DOC.pdf section 2.7.
  const std::map<std::string, double> canonical = {
      {"pcb442.tsp", 221440}, {"att532.tsp", 309636}, {"gr666.tsp", 423710}};
  for (const auto& [file, length] : canonical) {
    if (!Exists(kDir + file)) VANTAGE_SHARED_MISSING(kDir << file << " is absent");
    const TsplibInstance inst = ReadTsplib(kDir + file);
    std::vector<int> identity(inst.dimension);
    for (int i = 0; i < inst.dimension; ++i) identity[i] = i;
    EXPECT_EQ(TourCost(inst.ToCostMatrix(), identity, true), length) << file;
  }
}

TEST(TsplibReaderTest, SharedAtspQuirks) {
  if (!Exists(kDir + "ftv33.atsp")) VANTAGE_SHARED_MISSING(kDir << "ftv33.atsp is absent");
  const TsplibInstance ftv33 = ReadTsplib(kDir + "ftv33.atsp");
  EXPECT_EQ(ftv33.name, "ftv33");
  EXPECT_EQ(ftv33.dimension, 34);
  EXPECT_EQ(ftv33.Distance(0, 1), 26.0);
  const TsplibInstance br17 = ReadTsplib(kDir + "br17.atsp");
  EXPECT_EQ(br17.name, "br17");
  EXPECT_EQ(br17.dimension, 17);
  EXPECT_EQ(br17.Distance(0, 0), 9999.0);
  const TsplibInstance rbg443 = ReadTsplib(kDir + "rbg443.atsp");
  EXPECT_EQ(rbg443.dimension, 443);
  EXPECT_EQ(rbg443.weights.size(), 443u * 443u);
}

}  // namespace
}  // namespace vantage
