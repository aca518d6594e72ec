// Contact table: exact round trip, symmetric lookup, malformed rows refused
// with their line number, the wall-from-identical-pair rule, plane checks.
#include "common/files.h"
#include "fit/contact_table.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

using namespace softcrystal;

namespace
{
  const std::string header =
      std::string(ContactTable::header_line()) + "\n" + ContactTable::column_line() + "\n";

  std::string refusal(const std::string &rows)
  {
    try
      {
        ContactTable::parse(header + rows, "t.csv");
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "accepted";
  }
} // namespace

TEST(ContactTable, RoundTripIsExact)
{
  ContactTable table;
  ContactRow   row;
  row.kind          = ContactKind::pair("rubber", 5.1, "ptfe", 2.7);
  row.law           = PowerLawContact(0.1 + 0.2, 1.0 / 3.0, 2.0 + 1e-15);
  row.delta_min_mm  = 0.0153;
  row.delta_max_mm  = 1.53;
  row.rms_rel_error = 1.234567890123e-3;
  row.plane         = Plane::strain;
  row.thickness_mm  = 9;
  row.source        = "fe:abc123";
  table.add(row);
  table.add(ContactRow{
      ContactKind::wall("rubber", 5.1), PowerLawContact(1, 0, 1), {}, {}, {}, {}, {}, "published"});
  const auto path = std::filesystem::temp_directory_path() / "softcrystal_roundtrip.csv";
  table.write(path);
  const ContactTable back = ContactTable::read(path);
  ASSERT_EQ(back.rows().size(), 2u);
  EXPECT_EQ(back.to_csv(), table.to_csv());
  const ContactRow &r = back.rows()[0];
  EXPECT_EQ(r.law.k1(), 0.1 + 0.2);
  EXPECT_EQ(r.law.k2(), 1.0 / 3.0);
  EXPECT_EQ(r.law.alpha(), 2.0 + 1e-15);
  EXPECT_EQ(*r.rms_rel_error, 1.234567890123e-3);
  EXPECT_EQ(*r.plane, Plane::strain);
  EXPECT_TRUE(back.rows()[1].kind.is_wall());
  EXPECT_FALSE(back.rows()[1].plane.has_value());
  std::filesystem::remove(path);
}

TEST(ContactTable, LookupIsSymmetric)
{
  const auto table = ContactTable::read(source_path("scenes/published-table.csv"));
  const auto ab    = table.lookup({"rubber", 5.1, "ptfe", 2.7}, Plane::stress, 9);
  const auto ba    = table.lookup({"ptfe", 2.7, "rubber", 5.1}, Plane::stress, 9);
  EXPECT_EQ(ab.law.k1(), 2.6443);
  EXPECT_EQ(ba.law.k1(), 2.6443);
  EXPECT_EQ(ab.law.alpha(), ba.law.alpha());
}

TEST(ContactTable, MissNamesPairAndFile)
{
  const auto table = ContactTable::read(source_path("scenes/published-table.csv"));
  try
    {
      table.lookup({"rubber", 4.0, "steel", 2.7}, Plane::stress, 9);
      FAIL() << "lookup should miss";
    }
  catch (const InputError &e)
    {
      const std::string m = e.what();
      EXPECT_NE(m.find("published-table.csv"), std::string::npos) << m;
      EXPECT_NE(m.find("rubber:4-steel:2.7"), std::string::npos) << m;
    }
  // Plane must match what the scene asks for.
  EXPECT_THROW(table.lookup({"rubber", 5.1, "ptfe", 2.7}, Plane::strain, 9), InputError);
  EXPECT_THROW(table.lookup({"rubber", 5.1, "ptfe", 2.7}, Plane::stress, 5), InputError);
}

TEST(ContactTable, WallRowFollowsFromIdenticalPairExactly)
{
  const auto table = ContactTable::read(source_path("scenes/published-table.csv"));
  const auto pair = table.lookup(ContactKind::pair("rubber", 5.1, "rubber", 5.1), Plane::stress, 9);
  const auto wall = table.lookup(ContactKind::wall("rubber", 5.1), Plane::stress, 9);
  EXPECT_NE(wall.source.find("derived"), std::string::npos);
  for (const double d : {0.01, 0.3, 1.0})
    EXPECT_NEAR(wall.law.force(d), pair.law.force(2 * d), 1e-12 * pair.law.force(2 * d));
  EXPECT_THROW(table.lookup(ContactKind::wall("steel", 4.0), Plane::stress, 9), InputError);
}

TEST(ContactTable, SimilarityScalesARowExactly)
{
  const auto table = ContactTable::read(source_path("scenes/published-table.csv"));
  const auto row5 = table.lookup(ContactKind::pair("rubber", 5.0, "rubber", 5.0), Plane::stress, 9);
  const auto row51 =
      table.lookup(ContactKind::pair("rubber", 5.1, "rubber", 5.1), Plane::stress, 9);
  EXPECT_NE(row5.source.find("scaled:similarity"), std::string::npos) << row5.source;
  const double s = 5.0 / 5.1;
  for (const double d : {0.05, 0.5, 1.5})
    EXPECT_NEAR(row5.law.force(d), s * row51.law.force(d / s), 1e-12 * row5.law.force(d));
  // Same ratio, other materials order and a wall built on top of it.
  const auto hard = table.lookup(ContactKind::pair("ptfe", 2.5, "ptfe", 2.5), Plane::stress, 9);
  EXPECT_NE(hard.source.find("from ptfe:2.7-ptfe:2.7"), std::string::npos) << hard.source;
  const auto wall = table.lookup(ContactKind::wall("rubber", 5.0), Plane::stress, 9);
  EXPECT_NEAR(wall.law.force(0.4), row5.law.force(0.8), 1e-12);
  // The soft-hard pair at R = 5, r = 2.647 has the ratio of the 5.1/2.7 row.
  const auto sh = table.lookup(ContactKind::pair("rubber", 5.0, "ptfe", 2.7 * s), Plane::stress, 9);
  EXPECT_NE(sh.source.find("scaled:similarity"), std::string::npos) << sh.source;
}

TEST(ContactTable, NearestRatioIsMarkedWithAnErrorEstimate)
{
  const auto table = ContactTable::read(source_path("scenes/published-table.csv"));
  const auto row   = table.lookup(ContactKind::pair("rubber", 5.0, "ptfe", 2.5), Plane::stress, 9);
  EXPECT_NE(row.source.find("approx:nearest radius ratio 1.88889 (wanted 2)"), std::string::npos)
      << row.source;
  EXPECT_NE(row.source.find("est. error"), std::string::npos) << row.source;
  // Without the rules the same lookup misses.
  ContactTable strict = table;
  strict.set_rules({});
  EXPECT_THROW(strict.lookup(ContactKind::pair("rubber", 5.0, "ptfe", 2.5), Plane::stress, 9),
               InputError);
}

TEST(ContactTable, MalformedRowsRefusedWithLineNumber)
{
  const std::string good = "rubber,5.1,rubber,5.1,1.3,0.1,2.9,,,,stress,9,published\n";
  EXPECT_EQ(refusal(good), "accepted");
  const auto line3 = [](const std::string &m) { return m.find("t.csv:3") != std::string::npos; };
  // Missing column.
  auto m = refusal("rubber,5.1,rubber,5.1,1.3,0.1,2.9,,,stress,9,published\n");
  EXPECT_TRUE(line3(m)) << m;
  EXPECT_NE(m.find("13 columns"), std::string::npos) << m;
  // Text in a number.
  m = refusal("rubber,5.1,rubber,abc,1.3,0.1,2.9,,,,stress,9,published\n");
  EXPECT_TRUE(line3(m)) << m;
  EXPECT_NE(m.find("radius_b_mm = 'abc'"), std::string::npos) << m;
  // Negative k1.
  m = refusal("rubber,5.1,rubber,5.1,-1.3,0.1,2.9,,,,stress,9,published\n");
  EXPECT_TRUE(line3(m)) << m;
  EXPECT_NE(m.find("k1 = -1.3"), std::string::npos) << m;
  // alpha < 1.
  m = refusal("rubber,5.1,rubber,5.1,1.3,0.1,0.9,,,,stress,9,published\n");
  EXPECT_TRUE(line3(m)) << m;
  EXPECT_NE(m.find("alpha = 0.9"), std::string::npos) << m;
  // Duplicate key (the same pair written the other way round).
  m = refusal(good + "ptfe,2.7,rubber,5.1,1,1,2,,,,stress,9,x\n"
                     "rubber,5.1,ptfe,2.7,1,1,2,,,,stress,9,y\n");
  EXPECT_NE(m.find("t.csv:5"), std::string::npos) << m;
  EXPECT_NE(m.find("duplicate"), std::string::npos) << m;
  // Unknown plane, wall radius not inf.
  EXPECT_NE(refusal("rubber,5.1,rubber,5.1,1,1,2,,,,flat,9,x\n").find("stress|strain"),
            std::string::npos);
  EXPECT_NE(refusal("rubber,5.1,wall,5,1,1,2,,,,stress,9,x\n").find("radius_b_mm"),
            std::string::npos);
}

TEST(ContactTable, RefusesMissingSchemaLine)
{
  EXPECT_THROW(ContactTable::parse(std::string(ContactTable::column_line()) + "\n", "t.csv"),
               InputError);
  EXPECT_THROW(ContactTable::parse("", "t.csv"), InputError);
}

// The comments of a table are its rows' provenance: a rewrite keeps every
// one where it stood, also when a row is added or replaced.
TEST(ContactTable, RewritesKeepEveryCommentWhereItStood)
{
  const std::string text  = read_file(source_path("scenes/published-table.csv"));
  ContactTable      table = ContactTable::parse(text, "published-table.csv");
  EXPECT_EQ(table.to_csv(), text) << "an unchanged table is rewritten byte for byte";
  ContactTable with_note = ContactTable::parse(
      text + "# a note about the rows below\nrubber,7,rubber,7,1,0.1,3,,,,stress,9,mine\n",
      "t.csv");
  ContactRow row = with_note.rows().front();
  row.kind       = ContactKind::pair("rubber", 9.0, "rubber", 9.0);
  row.source     = "added";
  with_note.add(row);
  const std::string rewritten = with_note.to_csv();
  for (std::istringstream in(text); !in.eof();)
    {
      std::string line;
      std::getline(in, line);
      if (line.rfind("#", 0) == 0)
        {
          EXPECT_NE(rewritten.find(line + "\n"), std::string::npos) << line;
        }
    }
  EXPECT_NE(rewritten.find("# a note about the rows below\nrubber,7,"), std::string::npos)
      << rewritten;
  EXPECT_NE(rewritten.find(",added\n"), std::string::npos);
}

// The nearest-ratio approximation stops at the table's bound and says why.
TEST(ContactTable, AnApproximationBeyondItsBoundIsRefusedWithItsEstimate)
{
  ContactTable table = ContactTable::read(source_path("scenes/published-table.csv"));
  const auto   kind = ContactKind::pair("rubber", 5.1, "ptfe", 5.1); // ratio 1: far from 1.65, 1.89
  table.set_max_approximation_error(10);
  const std::string source = table.lookup(kind, Plane::stress, 9).source;
  EXPECT_NE(source.find("est. error"), std::string::npos) << source;
  table.set_max_approximation_error(0.03);
  try
    {
      table.lookup(kind, Plane::stress, 9);
      ADD_FAILURE() << "served: " << source;
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("estimated error is"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("softcrystal table"), std::string::npos) << e.what();
    }
  EXPECT_THROW(table.set_max_approximation_error(NAN), InputError);
}
