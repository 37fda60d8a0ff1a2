// Retargeting each corpus skeleton family onto mocap21 (and mvn23).
#include "mocap/retarget.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/fk.h"
#include "mocap/ops.h"
#include "mocap/rotation.h"
#include "mocap/synth.h"
#include "support/test_support.h"

#include <nlohmann/json.hpp>

namespace {

using Eigen::Vector3d;

struct Family {
  const char* file;    // under the corpus, or "bandai:" + clip
  const char* preset;  // expected detection
  // Source joints of two bones whose directions must agree (parent, child) per pair.
  const char* upper_leg;
  const char* lower_leg;
  const char* upper_arm;
  const char* lower_arm;
};

const Family kFamilies[] = {
    {"bandai:dataset-2_walk_normal_001.bvh", "bandai-namco", "UpperLeg_L", "LowerLeg_L",
     "UpperArm_R", "LowerArm_R"},
    {"assimp/01_01.bvh", "cmu", "LeftUpLeg", "LeftLeg", "RightArm", "RightForeArm"},
    {"deep_motion_editing/data__xia_test__angry_13_000.bvh", "xia", "LeftUpLeg", "LeftLeg",
     "RightArm", "RightForeArm"},
    {"bvh_python_20tab/test_freebvh.bvh", "mixamo", "mixamorig:LeftUpLeg", "mixamorig:LeftLeg",
     "mixamorig:RightArm", "mixamorig:RightForeArm"},
    {"zzzark_semi_mst/content__walk.bvh", "zzzark", "LeftUpLeg", "LeftLeg", "RightArm",
     "RightForeArm"},
    {"ammr/BVH_Xsens__S02_Trial01.bvh", "xsens-mvn", "LeftHip", "LeftKnee", "RightShoulder",
     "RightElbow"},
    {"bvh11/131_01.bvh", "cmu-3dsmax", "LeftHip", "LeftKnee", "RightShoulder", "RightElbow"},
};

std::string PathOf(const Family& fam) {
  const std::string f = fam.file;
  if (f.rfind("bandai:", 0) == 0) {
    const auto d = mocap_test::BandaiDir();
    return d.empty() ? "" : d + "/" + f.substr(7);
  }
  const auto d = mocap_test::CorpusDir();
  return d.empty() ? "" : d + "/" + f;
}

double AngleDeg(const Vector3d& a, const Vector3d& b) {
  return mocap::RadToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

TEST(Retarget, EachCorpusFamilyOntoMocap21) {
  MOCAP_REQUIRE_DATA(mocap_test::CorpusDir(), "BVH corpus");
  const auto canon = mocap::Mocap21Skeleton();
  for (const auto& fam : kFamilies) {
    SCOPED_TRACE(fam.file);
    const auto path = PathOf(fam);
    if (path.empty()) continue;
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(path), &s, &m);
    if (m.num_frames > 300) m = mocap::Cut(m, 0, 300);
    mocap::RetargetReport r;
    const auto out = mocap::Retarget(s, m, {}, &r);
    EXPECT_EQ(r.preset, fam.preset);
    ASSERT_EQ(out.num_frames, m.num_frames);
    ASSERT_EQ(out.num_joints, mocap::mocap21::kCount);
    const auto ws = mocap::ForwardKinematics(s, m);
    const auto wt = mocap::ForwardKinematics(canon, out);
    using namespace mocap::mocap21;
    const int ul = s.Find(fam.upper_leg), ll = s.Find(fam.lower_leg), ua = s.Find(fam.upper_arm),
              la = s.Find(fam.lower_arm);
    ASSERT_TRUE(ul >= 0 && ll >= 0 && ua >= 0 && la >= 0);
    double worst = 0;
    for (int f = 0; f < out.num_frames; ++f) {
      // Joint directions agree (every source here is Y up).
      worst = std::max(worst, AngleDeg(wt.position(f, LeftLowerLeg) - wt.position(f, LeftUpperLeg),
                                       ws.position(f, ll) - ws.position(f, ul)));
      worst =
          std::max(worst, AngleDeg(wt.position(f, RightLowerArm) - wt.position(f, RightUpperArm),
                                   ws.position(f, la) - ws.position(f, ua)));
      // Bone lengths are canonical.
      for (int j = 1; j < kCount; ++j)
        ASSERT_NEAR((wt.position(f, j) - wt.position(f, canon.parents[j])).norm(),
                    canon.offsets[j].norm(), 1e-9);
    }
    EXPECT_LT(worst, 0.01);
    EXPECT_LT(r.mean_deg, 6.0);
    // Feet on the floor: the lowest toe over most frames sits at its rest height (3 cm).
    std::vector<double> low;
    for (int f = 0; f < out.num_frames; ++f)
      low.push_back(std::min(wt.position(f, LeftToes).y(), wt.position(f, RightToes).y()));
    std::sort(low.begin(), low.end());
    EXPECT_NEAR(low[low.size() / 10], 0.03, 0.03);
    // Standing height: the head 1.2 to 1.7 m up in the median frame.
    std::vector<double> head;
    for (int f = 0; f < out.num_frames; ++f) head.push_back(wt.position(f, Head).y());
    std::sort(head.begin(), head.end());
    EXPECT_GT(head[head.size() / 2], 1.2);
    EXPECT_LT(head[head.size() / 2], 1.7);
  }
}

TEST(Retarget, UnitsAndRestPoseOfAScaledTPose) {
  // mocap21 itself in centimetres, every frame the rest pose: comes back as the rest pose.
  auto s = mocap::Mocap21Skeleton();
  for (auto& o : s.offsets) o *= 100;
  auto m = mocap::Motion::Zero(5, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < 5; ++f)
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
  mocap::RetargetReport r;
  const auto out = mocap::Retarget(s, m, {}, &r);
  EXPECT_EQ(r.preset, "mocap21");
  EXPECT_EQ(r.source_units, "cm");
  EXPECT_EQ(r.alignment, "rest");
  EXPECT_NEAR(r.root_scale, 0.01, 1e-12);
  for (int f = 0; f < 5; ++f) {
    EXPECT_VEC_NEAR(out.translation(f, 0), Vector3d(0, 0.95, 0), 1e-9);
    for (int j = 0; j < s.num_joints(); ++j)
      EXPECT_QUAT_NEAR(out.rotation(f, j), Eigen::Quaterniond::Identity(), 1e-9);
  }
}

TEST(Retarget, UserMapAndErrors) {
  auto s = mocap::Mocap21Skeleton();
  for (auto& n : s.names) n = "x_" + n;
  auto m = mocap::Motion::Zero(2, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
  try {
    mocap::Retarget(s, m);
    ADD_FAILURE() << "no error for unknown names";
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("unmapped"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("LeftToes"), std::string::npos);
  }
  std::string json = "{\"target\": \"mocap21\", \"joints\": {";
  for (int j = 0; j < s.num_joints(); ++j)
    json += std::string(j ? "," : "") + "\"" + std::string(mocap::mocap21::kNames[j]) + "\": \"" +
            s.names[j] + "\"";
  json += "}}";
  mocap::RetargetOptions o;
  o.map = mocap::ParseJointMap(json);
  const auto out = mocap::Retarget(s, m, o);
  EXPECT_VEC_NEAR(out.translation(1, 0), Vector3d(0, 0.95, 0), 1e-9);
  EXPECT_THROW(mocap::ParseJointMap("{\"joints\": {\"Pelvis\": \"x\"}}"), mocap::ParseError);
  EXPECT_THROW(mocap::ParseJointMap("{\"joints\": "), mocap::ParseError);
  // Mixamo under another namespace.
  auto mix = mocap::Mocap21Skeleton();
  const char* names[] = {
      "Hips",      "Spine",       "Spine2",      "Neck",          "Head",        "LeftShoulder",
      "LeftArm",   "LeftForeArm", "LeftHand",    "RightShoulder", "RightArm",    "RightForeArm",
      "RightHand", "LeftUpLeg",   "LeftLeg",     "LeftFoot",      "LeftToeBase", "RightUpLeg",
      "RightLeg",  "RightFoot",   "RightToeBase"};
  for (int j = 0; j < mix.num_joints(); ++j) mix.names[j] = std::string("mixamorig7:") + names[j];
  const auto map = mocap::DetectJointMap(mix);
  EXPECT_EQ(map.preset, "mixamo");
  EXPECT_EQ(map.source[0], "mixamorig7:Hips");
}

TEST(Retarget, BandaiOntoMvn23SharesTheSpine) {
  const auto d = mocap_test::BandaiDir();
  MOCAP_REQUIRE_DATA(d, "Bandai-Namco clips");
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(d + "/dataset-2_walk_normal_001.bvh"), &s, &m);
  mocap::RetargetOptions o;
  o.target = mocap::RetargetTarget::Mvn23;
  mocap::RetargetReport r;
  const auto out = mocap::Retarget(s, m, o, &r);
  const auto t = mocap::Mvn23Skeleton();
  const auto w = mocap::ForwardKinematics(t, out);
  const auto ws = mocap::ForwardKinematics(s, m);
  for (int f = 0; f < out.num_frames; f += 10) {
    // Chest -> Chest2 -> Chest3 -> Chest4 lie on the source's Spine -> Chest segment.
    const Vector3d a = w.position(f, 1), b = w.position(f, 4);
    for (int k : {2, 3}) EXPECT_LT(AngleDeg(w.position(f, k) - a, b - a), 0.01);
    EXPECT_LT(AngleDeg(b - a, ws.position(f, s.Find("Chest")) - ws.position(f, s.Find("Spine"))),
              0.01);
    // Each in-between joint takes a share of the twist: local rotations equal.
    EXPECT_QUAT_NEAR(out.rotation(f, 2), out.rotation(f, 3), 0.02);
  }
}

}  // namespace

namespace {

TEST(Retarget, ZUpSourceComesOutStanding) {
  // mocap21 posed lying in a Z-up world (the whole body turned +90 degrees about X).
  const auto s = mocap::Mocap21Skeleton();
  auto m = mocap::Motion::Zero(3, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < 3; ++f) {
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
    m.translation(f, 0) = Vector3d(0.1 * f, 0, 0.95);
    m.rotation(f, 0) = Eigen::Quaterniond(Eigen::AngleAxisd(mocap::kPi / 2, Vector3d::UnitX()));
  }
  mocap::RetargetReport r;
  const auto out = mocap::Retarget(s, m, {}, &r);
  EXPECT_EQ(r.source_up, "+Z");
  const auto w = mocap::ForwardKinematics(s, out);
  using namespace mocap::mocap21;
  for (int f = 0; f < 3; ++f) {
    EXPECT_NEAR(w.position(f, Hips).y(), 0.95, 1e-9);
    EXPECT_NEAR(w.position(f, Head).y(), 1.50, 1e-9);
    EXPECT_NEAR(w.position(f, LeftToes).y(), 0.03, 1e-9);
    EXPECT_NEAR(w.position(f, Hips).x(), 0.1 * f, 1e-9);
  }
  EXPECT_LT(r.worst_deg, 1e-6);
}

}  // namespace

namespace {

// ---- Bandai-Namco retargets exactly as before ------------------------------------------------

// Checksums of the retargeted motion the code gave before matching by meaning, synthesized
// joints and the shape fit existed (computed from its output, bit for bit): per mocap21 joint
// the sums over frames of (w, x, y, z) of the local rotation (sign chosen with w >= 0), the
// same weighted by (frame % 7 + 1), and the root translation's two sums.
struct BandaiGolden {
  const char* clip;
  int frames;
  double q[21][4];
  double qw[21][4];
  double t[3];
  double tw[3];
};
const BandaiGolden kBandaiGolden[] = {
    {"dataset-2_walk_normal_001.bvh",
     273,
     {{272.13067924569128, -7.878444250741989, -9.880013180804804, -2.8077318519010679},
      {272.84273092147157, 6.439179890807714, -1.7626067808774066, 1.2939941048905774},
      {272.41318702676591, 11.229997709083101, 5.3725995265278357, 2.6189715287157576},
      {272.83243740136578, 4.4959087723279545, -2.9859815197677841, 6.3663949121388779},
      {272.87854836039219, -5.5890783380284219, -1.3353965960016168, 0.088473087115391133},
      {269.1187443612215, -0.096586705848519736, 45.345154694993276, 3.5818412259667052},
      {212.37403603945214, -12.533102915520713, -20.032319392310391, -165.91540994012485},
      {265.23079705338716, 8.212875730592625, -49.079849008214239, -26.650155488885172},
      {272.62507261899867, -0.99421229290106217, 2.965883919093518, 9.690926639964168},
      {269.22118970785664, 0.097935473615949925, -41.422386994792355, 16.996778709270011},
      {219.92219678509551, -25.123949432285535, 16.13036936818493, 154.42500793459291},
      {266.70201043837079, 11.870598763819068, 40.602433408419081, 26.176403537557235},
      {272.51563659528421, -1.7364625473663335, -0.87117742371153806, -14.148769189250942},
      {269.81333386272809, -19.732710039588142, 9.1277562366711216, 7.8114252860552895},
      {258.91675172749081, 73.799441818387464, 0.071822483918517074, -5.8740201901789693},
      {269.53331731575736, 28.89269610307807, 11.308362952345991, 8.2694031447385399},
      {272.55113743307396, -7.2462597596779208, 0.065596048386758338, -0.51843329113283765},
      {269.77998887330688, -21.766321813676353, 3.9009766002582653, -3.4028332670309593},
      {260.07128492882936, 68.837916192610052, -0.039119700153402583, 16.220570008385184},
      {267.41040316378644, 32.271465901365794, -30.502444181040687, -11.767246672528394},
      {272.68070228394731, -6.1147687374162905, -0.26576162659666491, 0.24586261477761437}},
     {{1088.4963738925117, -31.790264244753171, -39.776963684787432, -11.404805576195642},
      {1091.3676590244384, 25.85161528039686, -6.9889522456691315, 5.2398103792452924},
      {1089.6368200944137, 45.109606569665232, 21.612241134938667, 10.604212632093846},
      {1091.3290061774223, 17.939251732386396, -11.997621720556227, 25.521010700653797},
      {1091.5055672112665, -22.534788087613897, -5.5079056044257415, 0.42194521222083509},
      {1076.4817593142475, -0.37448474692177014, 181.33719327806435, 14.391665117383472},
      {849.48083358788188, -50.045942632990169, -79.696951105737185, -663.7385900696695},
      {1060.9742633945391, 32.883702712345602, -195.93373845747578, -106.4425442746857},
      {1090.4876981730472, -3.9845471301980258, 12.092206785161519, 38.77551691169873},
      {1076.9036443362297, 0.39703663930333999, -165.56344392388499, 68.00057965124887},
      {879.48174516659788, -101.10209493843148, 64.889852272482372, 617.76611671530372},
      {1066.9453532991868, 47.280264427740697, 162.43361032337495, 104.64647596678448},
      {1090.06349349116, -6.9688198192669653, -3.3674546471903737, -56.806004358797153},
      {1079.1740071437944, -78.950682937495117, 37.056600052560647, 31.507544917685422},
      {1035.3546026435049, 296.00429599811787, 0.25339450890052156, -23.568096051525718},
      {1078.4684846236082, 114.14030573887113, 45.04354496866204, 32.881312381527536},
      {1090.0525277252659, -30.284815326154295, 0.35666356167615682, -1.9355622041004164},
      {1079.145784807961, -87.123835905459146, 16.282079924236058, -13.488982869210176},
      {1040.2343720390295, 276.04598211675761, -0.17710293372572408, 65.041891988095955},
      {1069.4628066691041, 130.1332747709026, -121.60218560913852, -47.590021912920491},
      {1090.7676471399443, -23.883210371219345, -0.97702740701929403, 1.0945667560286036}},
     {4.2473022113658301, 262.40980408680792, -212.85325591671059},
     {16.839059564261614, 1049.6246396410081, -810.03627381230024}},
    {"dataset-2_raise-up-both-hands_active_001.bvh",
     38,
     {{37.961429850195685, -1.2818271254312275, -0.53298122379638058, -0.42660278172490496},
      {37.993933677273333, 0.18614367089915326, -0.072176002115404134, 0.076086782506961506},
      {37.970249230485983, 0.14311078502232721, -0.74668597344010934, 0.14765514016969195},
      {37.983689282184038, 0.086855149408615523, -0.39574749910554324, 0.66925887548311447},
      {37.985182063196852, 0.9150832102353269, -0.35049024229518805, -0.031898972996858461},
      {37.081846321813856, 0.45687589874587237, 7.1527220291919464, 2.2411779707063064},
      {31.452264056229453, -10.041552693863625, -7.7292137624148793, -6.5956266265584169},
      {33.810554331208181, -2.7633707045951845, -15.009585693100725, 0.012784623040386297},
      {37.963479528409302, -0.083666093335783329, 0.28936801298825932, 0.82500655511762999},
      {37.368106075258595, 0.38081950875596665, -5.6336019528607419, -1.2790223057863421},
      {31.242560881053205, -12.282990306600411, 7.7088678158033694, 5.806572218920051},
      {34.738879224747812, -1.5844239622484142, 13.132036456879318, 2.840999385459241},
      {37.937206587258558, 0.049842428402260983, 0.3075147147964854, -1.4509277460958219},
      {37.881994740206501, -1.590102135594156, 0.2964642208096685, 2.1192747904557363},
      {36.951890315316952, 7.7616442303075939, 0.084839019013318584, -1.578354965652313},
      {37.899318027547004, 1.6300502952098086, 0.91353685504760995, -0.49299941301761679},
      {37.999982727865017, 0.030504542520260663, 0.00055018229084447391, 0.0010757288994001019},
      {37.707482019616243, -1.2864781052900185, -3.8616913219911493, -1.1460409372742586},
      {36.998747559273006, 7.5014482692148343, 0.014363832431443012, 1.5579858599121112},
      {37.863267918337989, 1.8699660113912167, 0.89173898783994243, -0.081121222937926285},
      {37.993360774833107, -0.67912786700058714, 0.019387821874107192, -0.050442301706560874}},
     {{145.87609179864251, -4.6265905566411396, -1.9295937803669929, -1.5907863336753589},
      {145.9848052747906, 0.42394944421643194, -0.2939117785948534, 0.27260341492520435},
      {145.91408755248042, -0.031891384962794825, -2.9021659267517945, 0.5277024843485324},
      {145.93680614051272, 0.58199593800654337, -1.5620637284848931, 2.5974812767224233},
      {145.94190566141754, 3.6127883807936758, -1.4155319778292013, -0.059215418906736011},
      {142.38310495490077, 1.8305321834499748, 27.792781040332542, 9.00542092645615},
      {120.94360709517298, -40.918799218211646, -30.007458705192306, -23.119224945579695},
      {129.43572567156141, -11.619060973044315, -58.867708047798978, -0.085053139609757772},
      {145.85880009854048, -0.32273946750358806, 1.0246893859193775, 3.4115409506244245},
      {143.52072612359316, 1.5218053058260097, -21.89267682791537, -5.4295095095406776},
      {120.04789963336322, -49.801036707056532, 29.761162170237078, 20.016667724249846},
      {133.18269598516895, -6.5113771887949019, 51.252767328351148, 11.113915183395791},
      {145.76622426395292, 0.16925380980928442, 1.1482336811437786, -5.7127785873600905},
      {145.63256294213789, -5.4414175275992775, 1.184931940231668, 7.9132504316979428},
      {142.68801656460471, 28.157721939806002, 0.33727297598230033, -5.7199657583176435},
      {145.65510372800861, 7.1030570691161037, 3.4248990910341153, -2.0169337001918599},
      {145.9999113197857, 0.13181115248710742, 0.0023682288532744216, 0.0046166680331867016},
      {144.93641256118565, -4.278207027474429, -15.149336972411074, -4.2907766333355495},
      {142.83940242205313, 27.224422202357967, 0.053444230805470311, 5.6546534353529037},
      {145.52213610213732, 8.0533079791012874, 3.6356386983637874, -0.23821719236622454},
      {145.97349993077762, -2.7115425026656488, 0.0790469933176777, -0.19681117255724973}},
     {-0.52921889745838124, 36.939285649466321, -0.7849196825437269},
     {-2.0599175685700652, 142.5018682663208, -2.8847534508498991}},
};

TEST(Retarget, BandaiClipsRetargetExactlyAsBefore) {
  const auto d = mocap_test::BandaiDir();
  MOCAP_REQUIRE_DATA(d, "Bandai-Namco clips");
  for (const auto& g : kBandaiGolden) {
    SCOPED_TRACE(g.clip);
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(d + "/" + g.clip), &s, &m);
    mocap::RetargetReport r;
    const auto out = mocap::Retarget(s, m, {}, &r);
    EXPECT_EQ(r.preset, "bandai-namco");
    EXPECT_TRUE(r.synthesized.empty());
    EXPECT_TRUE(r.shape_fitted.empty());
    ASSERT_EQ(out.num_frames, g.frames);
    const double tol = 1e-9 * g.frames * 7;  // each value within 1e-9
    for (int j = 0; j < 21; ++j) {
      double q[4] = {0, 0, 0, 0}, qw[4] = {0, 0, 0, 0};
      for (int f = 0; f < out.num_frames; ++f) {
        const auto& r4 = out.rotation(f, j);
        const double sg = r4.w() < 0 ? -1 : 1;
        const double v[4] = {sg * r4.w(), sg * r4.x(), sg * r4.y(), sg * r4.z()};
        for (int k = 0; k < 4; ++k) {
          q[k] += v[k];
          qw[k] += (f % 7 + 1) * v[k];
        }
      }
      for (int k = 0; k < 4; ++k) {
        EXPECT_NEAR(q[k], g.q[j][k], tol) << "joint " << j;
        EXPECT_NEAR(qw[k], g.qw[j][k], tol) << "joint " << j;
      }
    }
    double t[3] = {0, 0, 0}, tw[3] = {0, 0, 0};
    for (int f = 0; f < out.num_frames; ++f)
      for (int k = 0; k < 3; ++k) {
        t[k] += out.translation(f, 0)[k];
        tw[k] += (f % 7 + 1) * out.translation(f, 0)[k];
      }
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(t[k], g.t[k], tol);
      EXPECT_NEAR(tw[k], g.tw[k], tol);
    }
    // Its bones are rigid, so the motion's error is 0 and the proportions are all in rest_deg.
    EXPECT_LT(r.worst_deg, 1e-4);
    EXPECT_NEAR(r.raw_worst_deg, 10.333, 0.01);  // LeftUpperLeg, as the old report gave
  }
}

// ---- Skeletons no preset names: matched by meaning, missing joints synthesized ---------------

// A labelled source made from mocap21 (a synthesized walk): joints renamed, removed, or with
// extra joints inserted, so that the truth is the mocap21 motion itself.
struct Source {
  mocap::Skeleton skeleton;
  mocap::Motion motion;
};

Source Walk() {
  mocap::SynthOptions o;
  o.frames = 90;
  Source s{mocap::Mocap21Skeleton(), mocap::SynthesizeClip("walk", "proud", 2, o).motion};
  // Give every joint some twist and bend so that nothing is trivially at rest.
  for (int f = 0; f < s.motion.num_frames; ++f)
    for (int j = 1; j < s.motion.num_joints; ++j)
      s.motion.rotation(f, j) =
          (s.motion.rotation(f, j) *
           Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * std::sin(0.05 * f + j), Vector3d::UnitY())))
              .normalized();
  return s;
}

// Renames joints (mocap21 name -> new name); joints mapped to "" are dropped (leaves only).
Source Rename(const Source& in, const std::map<std::string, std::string>& names) {
  Source out;
  std::vector<int> keep, index(in.skeleton.num_joints(), -1);
  for (int j = 0; j < in.skeleton.num_joints(); ++j) {
    const auto it = names.find(in.skeleton.names[j]);
    const std::string n = it == names.end() ? in.skeleton.names[j] : it->second;
    if (n.empty()) continue;
    const int p = in.skeleton.parents[j];
    index[j] = out.skeleton.Add(n, p < 0 ? -1 : index[p], in.skeleton.offsets[j]);
    keep.push_back(j);
  }
  out.motion = mocap::Motion::Zero(in.motion.num_frames, static_cast<int>(keep.size()),
                                   in.motion.frame_time);
  for (int f = 0; f < in.motion.num_frames; ++f)
    for (std::size_t k = 0; k < keep.size(); ++k) {
      out.motion.rotation(f, static_cast<int>(k)) = in.motion.rotation(f, keep[k]);
      out.motion.translation(f, static_cast<int>(k)) = in.motion.translation(f, keep[k]);
    }
  return out;
}

// Inserts a twist bone into the bone parent -> `child` (named by the source's names): half way
// along, turning about the bone by a varying angle that the child's rotation undoes, so that
// every position and every other joint's world rotation stay as they were.
Source InsertTwist(const Source& in, const std::string& child, const std::string& name) {
  Source out;
  const int c = in.skeleton.Find(child);
  std::vector<int> index(in.skeleton.num_joints(), -1);
  int twist = -1;
  for (int j = 0; j < in.skeleton.num_joints(); ++j) {
    const int p = in.skeleton.parents[j];
    if (j == c) {
      twist = out.skeleton.Add(name, index[p], 0.5 * in.skeleton.offsets[j]);
      index[j] = out.skeleton.Add(in.skeleton.names[j], twist, 0.5 * in.skeleton.offsets[j]);
    } else {
      index[j] =
          out.skeleton.Add(in.skeleton.names[j], p < 0 ? -1 : index[p], in.skeleton.offsets[j]);
    }
  }
  out.motion =
      mocap::Motion::Zero(in.motion.num_frames, out.skeleton.num_joints(), in.motion.frame_time);
  const Vector3d axis = in.skeleton.offsets[c].normalized();
  for (int f = 0; f < in.motion.num_frames; ++f) {
    for (int j = 0; j < in.skeleton.num_joints(); ++j) {
      out.motion.rotation(f, index[j]) = in.motion.rotation(f, j);
      out.motion.translation(f, index[j]) =
          j == c ? Vector3d(0.5 * in.skeleton.offsets[j]) : in.motion.translation(f, j);
    }
    const Eigen::Quaterniond tw(Eigen::AngleAxisd(0.6 * std::sin(0.1 * f), axis));
    out.motion.rotation(f, twist) = tw;
    out.motion.translation(f, twist) = 0.5 * in.skeleton.offsets[c];
    out.motion.rotation(f, index[c]) = (tw.conjugate() * in.motion.rotation(f, c)).normalized();
  }
  return out;
}

// World positions of a retargeted motion on mocap21.
mocap::WorldPose Posed(const mocap::Motion& m) {
  return mocap::ForwardKinematics(mocap::Mocap21Skeleton(), m);
}

double MaxDistance(const mocap::WorldPose& a, const mocap::WorldPose& b, int joint = -1) {
  double worst = 0;
  for (int f = 0; f < a.num_frames; ++f)
    for (int j = 0; j < a.num_joints; ++j)
      if (joint < 0 || j == joint)
        worst = std::max(worst, (a.position(f, j) - b.position(f, j)).norm());
  return worst;
}

TEST(RetargetByMeaning, MissingToesAreSynthesizedAtTheRestOffset) {
  // Perception Neuron style names, no toe joints: the toes come out where the source's own
  // toes were (the source foot's rotation carries the canonical toe offset).
  const Source full = Walk();
  const Source noToes = Rename(full, {{"Chest", "Spine1"},
                                      {"LeftUpperArm", "LeftArm"},
                                      {"LeftLowerArm", "LeftForeArm"},
                                      {"RightUpperArm", "RightArm"},
                                      {"RightLowerArm", "RightForeArm"},
                                      {"LeftUpperLeg", "LeftUpLeg"},
                                      {"LeftLowerLeg", "LeftLeg"},
                                      {"RightUpperLeg", "RightUpLeg"},
                                      {"RightLowerLeg", "RightLeg"},
                                      {"LeftToes", ""},
                                      {"RightToes", ""}});
  ASSERT_EQ(noToes.skeleton.num_joints(), 19);
  mocap::RetargetReport r;
  const auto out = mocap::Retarget(noToes.skeleton, noToes.motion, {}, &r);
  const auto truth = mocap::Retarget(full.skeleton, full.motion);
  EXPECT_LT(MaxDistance(Posed(out), Posed(truth)), 1e-9);
  EXPECT_LT(MaxDistance(Posed(out), Posed(truth), mocap::mocap21::LeftToes), 1e-9);
  ASSERT_EQ(r.synthesized.size(), 2u);
  EXPECT_EQ(r.synthesized[0].rfind("LeftToes: no source joint; placed at the canonical rest offset "
                                   "from LeftFoot, turning with the source LeftFoot",
                                   0),
            0u)
      << r.synthesized[0];
  EXPECT_EQ(r.sources[mocap::mocap21::LeftToes], "");
  EXPECT_TRUE(r.joints[mocap::mocap21::LeftToes - 1].synthesized);
  // The same toes onto mvn23.
  mocap::RetargetOptions o;
  o.target = mocap::RetargetTarget::Mvn23;
  mocap::RetargetReport r23;
  mocap::Retarget(noToes.skeleton, noToes.motion, o, &r23);
  EXPECT_EQ(r23.synthesized.size(), 4u);  // two toes, Chest2 and Chest3
}

TEST(RetargetByMeaning, DazNamesAndTwistBonesMapWithoutAFile) {
  const Source full = Walk();
  const auto truth = Posed(mocap::Retarget(full.skeleton, full.motion));
  // Daz Genesis 2 names.
  const std::map<std::string, std::string> g2 = {{"Hips", "hip"},
                                                 {"Spine", "abdomen"},
                                                 {"Chest", "chest"},
                                                 {"Neck", "neck"},
                                                 {"Head", "head"},
                                                 {"LeftShoulder", "lCollar"},
                                                 {"LeftUpperArm", "lShldr"},
                                                 {"LeftLowerArm", "lForeArm"},
                                                 {"LeftHand", "lHand"},
                                                 {"RightShoulder", "rCollar"},
                                                 {"RightUpperArm", "rShldr"},
                                                 {"RightLowerArm", "rForeArm"},
                                                 {"RightHand", "rHand"},
                                                 {"LeftUpperLeg", "lThigh"},
                                                 {"LeftLowerLeg", "lShin"},
                                                 {"LeftFoot", "lFoot"},
                                                 {"LeftToes", "lToe"},
                                                 {"RightUpperLeg", "rThigh"},
                                                 {"RightLowerLeg", "rShin"},
                                                 {"RightFoot", "rFoot"},
                                                 {"RightToes", "rToe"}};
  {
    const Source daz = Rename(full, g2);
    mocap::RetargetReport r;
    const auto out = mocap::Retarget(daz.skeleton, daz.motion, {}, &r);
    EXPECT_EQ(r.preset, "by-meaning");
    for (int j = 0; j < mocap::mocap21::kCount; ++j)
      EXPECT_EQ(r.sources[j], g2.at(std::string(mocap::mocap21::kNames[j])));
    EXPECT_TRUE(r.synthesized.empty());
    EXPECT_LT(MaxDistance(Posed(out), truth), 1e-9);
  }
  // Daz Genesis 3 names with twist bones in the arms and thighs, and other rigs' spellings.
  {
    std::map<std::string, std::string> g3 = g2;
    g3["Spine"] = "abdomenLower";
    g3["Chest"] = "chestUpper";
    g3["Neck"] = "neckLower";
    g3["LeftUpperArm"] = "lShldrBend";
    g3["LeftLowerArm"] = "lForearmBend";
    g3["RightUpperArm"] = "rShldrBend";
    g3["RightLowerArm"] = "rForearmBend";
    g3["LeftUpperLeg"] = "lThighBend";
    g3["RightUpperLeg"] = "rThighBend";
    Source daz = Rename(full, g3);
    daz = InsertTwist(daz, "lForearmBend", "lShldrTwist");
    daz = InsertTwist(daz, "lHand", "lForearmTwist");
    daz = InsertTwist(daz, "rForearmBend", "rShldrTwist");
    daz = InsertTwist(daz, "lShin", "lThighTwist");
    daz = InsertTwist(daz, "rShin", "rThighTwist");
    ASSERT_EQ(daz.skeleton.num_joints(), 26);
    // The inserted bones change nothing in the source's own pose.
    const auto ws = mocap::ForwardKinematics(daz.skeleton, daz.motion);
    const auto wf = mocap::ForwardKinematics(full.skeleton, full.motion);
    EXPECT_LT(
        (ws.position(40, daz.skeleton.Find("lHand")) - wf.position(40, mocap::mocap21::LeftHand))
            .norm(),
        1e-12);
    mocap::RetargetReport r;
    const auto out = mocap::Retarget(daz.skeleton, daz.motion, {}, &r);
    EXPECT_EQ(r.preset, "by-meaning");
    EXPECT_EQ(r.sources[mocap::mocap21::LeftUpperArm], "lShldrBend");
    EXPECT_EQ(r.sources[mocap::mocap21::LeftLowerArm], "lForearmBend");
    EXPECT_EQ(r.sources[mocap::mocap21::RightUpperLeg], "rThighBend");
    EXPECT_LT(MaxDistance(Posed(out), truth), 1e-9);
  }
  // 3ds Max Biped and "_L"-suffixed names.
  {
    const Source biped = Rename(full, {{"Hips", "Bip01 Pelvis"},
                                       {"Spine", "Bip01 Spine"},
                                       {"Chest", "Bip01 Spine1"},
                                       {"Neck", "Bip01 Neck"},
                                       {"Head", "Bip01 Head"},
                                       {"LeftShoulder", "Bip01 L Clavicle"},
                                       {"LeftUpperArm", "Bip01 L UpperArm"},
                                       {"LeftLowerArm", "Bip01 L Forearm"},
                                       {"LeftHand", "Bip01 L Hand"},
                                       {"RightShoulder", "Bip01 R Clavicle"},
                                       {"RightUpperArm", "Bip01 R UpperArm"},
                                       {"RightLowerArm", "Bip01 R Forearm"},
                                       {"RightHand", "Bip01 R Hand"},
                                       {"LeftUpperLeg", "Bip01 L Thigh"},
                                       {"LeftLowerLeg", "Bip01 L Calf"},
                                       {"LeftFoot", "Bip01 L Foot"},
                                       {"LeftToes", "Bip01 L Toe0"},
                                       {"RightUpperLeg", "Bip01 R Thigh"},
                                       {"RightLowerLeg", "Bip01 R Calf"},
                                       {"RightFoot", "Bip01 R Foot"},
                                       {"RightToes", "Bip01 R Toe0"}});
    mocap::RetargetReport r;
    const auto out = mocap::Retarget(biped.skeleton, biped.motion, {}, &r);
    EXPECT_EQ(r.preset, "by-meaning");
    EXPECT_EQ(r.sources[mocap::mocap21::LeftLowerLeg], "Bip01 L Calf");
    EXPECT_LT(MaxDistance(Posed(out), truth), 1e-9);
  }
}

TEST(RetargetByMeaning, NoSeparateChestTheArmsBranchPointIsTheChest) {
  // PyMO's affective walk and similar files: Hips -> Spine -> (Neck, shoulders). The joint the
  // arms leave from is the Chest; Spine is made on the line from Hips to it.
  Source full = Walk();
  for (int f = 0; f < full.motion.num_frames; ++f)
    full.motion.rotation(f, mocap::mocap21::Chest) = Eigen::Quaterniond::Identity();
  Source noChest;
  {
    const auto& sk = full.skeleton;
    std::vector<int> index(sk.num_joints(), -1);
    for (int j = 0; j < sk.num_joints(); ++j) {
      if (j == mocap::mocap21::Chest) continue;
      int p = sk.parents[j];
      Vector3d off = sk.offsets[j];
      if (p == mocap::mocap21::Chest) {
        off += sk.offsets[p];
        p = sk.parents[p];
      }
      const std::string name = j == mocap::mocap21::LeftUpperArm    ? "LeftArm"
                               : j == mocap::mocap21::RightUpperArm ? "RightArm"
                               : j == mocap::mocap21::LeftLowerArm  ? "LeftForeArm"
                               : j == mocap::mocap21::RightLowerArm ? "RightForeArm"
                               : j == mocap::mocap21::LeftUpperLeg  ? "LeftUpLeg"
                               : j == mocap::mocap21::RightUpperLeg ? "RightUpLeg"
                               : j == mocap::mocap21::LeftLowerLeg  ? "LeftLeg"
                               : j == mocap::mocap21::RightLowerLeg ? "RightLeg"
                               : j == mocap::mocap21::LeftToes      ? "LeftToeBase"
                               : j == mocap::mocap21::RightToes     ? "RightToeBase"
                                                                    : sk.names[j];
      index[j] = noChest.skeleton.Add(name, p < 0 ? -1 : index[p], off);
    }
    noChest.motion = mocap::Motion::Zero(full.motion.num_frames, 20, full.motion.frame_time);
    for (int f = 0; f < full.motion.num_frames; ++f)
      for (int j = 0; j < sk.num_joints(); ++j) {
        if (index[j] < 0) continue;
        noChest.motion.rotation(f, index[j]) = full.motion.rotation(f, j);
        noChest.motion.translation(f, index[j]) = noChest.skeleton.offsets[index[j]];
        if (j == 0) noChest.motion.translation(f, 0) = full.motion.translation(f, 0);
      }
  }
  mocap::RetargetReport r;
  const auto out = mocap::Retarget(noChest.skeleton, noChest.motion, {}, &r);
  EXPECT_EQ(r.preset, "by-meaning");
  EXPECT_EQ(r.sources[mocap::mocap21::Chest], "Spine");
  EXPECT_EQ(r.sources[mocap::mocap21::Spine], "");
  ASSERT_EQ(r.synthesized.size(), 1u);
  EXPECT_EQ(r.synthesized[0].rfind("Spine: no source joint; on the line from Hips (Hips) to "
                                   "Chest (Spine)",
                                   0),
            0u)
      << r.synthesized[0];
  // Every limb bone points as the source's does.
  const auto wt = Posed(out);
  const auto ws = mocap::ForwardKinematics(noChest.skeleton, noChest.motion);
  using namespace mocap::mocap21;
  const std::vector<std::pair<int, std::string>> chain = {{LeftUpperArm, "LeftArm"},
                                                          {LeftLowerArm, "LeftForeArm"},
                                                          {LeftHand, "LeftHand"},
                                                          {LeftUpperLeg, "LeftUpLeg"},
                                                          {LeftLowerLeg, "LeftLeg"},
                                                          {LeftFoot, "LeftFoot"},
                                                          {Neck, "Neck"},
                                                          {Head, "Head"}};
  double worst = 0;
  for (int f = 0; f < out.num_frames; ++f)
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      if (chain[k].first == LeftHand || chain[k].first == LeftFoot) continue;
      const int a = chain[k].first, b = chain[k + 1].first;
      const int sa = noChest.skeleton.Find(chain[k].second),
                sb = noChest.skeleton.Find(chain[k + 1].second);
      worst = std::max(worst, AngleDeg(wt.position(f, b) - wt.position(f, a),
                                       ws.position(f, sb) - ws.position(f, sa)));
    }
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(r.worst_deg, 1e-4);  // the source is rigid: nothing but proportions differ
}

TEST(RetargetShapeFit, ABendingLowerBackDoesNotTiltThePelvis) {
  // CMU's Hips -> LowerBack (at the Hips, offset 0) -> Spine: the lower back bends +-20 degrees
  // against the hips while the legs stay rigid with them. The pelvis must follow the hips (its
  // leg bones barely move), and the bend must show in the Spine bone's error.
  Source full = Walk();
  Source cmu;
  {
    const auto& sk = full.skeleton;
    std::vector<int> index(sk.num_joints(), -1);
    int lower_back = -1;
    for (int j = 0; j < sk.num_joints(); ++j) {
      int p = sk.parents[j] < 0 ? -1 : index[sk.parents[j]];
      if (j == mocap::mocap21::Spine) {
        lower_back = cmu.skeleton.Add("LowerBack", index[0], Vector3d::Zero());
        p = lower_back;
      }
      index[j] = cmu.skeleton.Add(sk.names[j], p, sk.offsets[j]);
    }
    cmu.motion = mocap::Motion::Zero(full.motion.num_frames, 22, full.motion.frame_time);
    for (int f = 0; f < full.motion.num_frames; ++f) {
      for (int j = 0; j < sk.num_joints(); ++j) {
        cmu.motion.rotation(f, index[j]) = full.motion.rotation(f, j);
        cmu.motion.translation(f, index[j]) = full.motion.translation(f, j);
      }
      cmu.motion.rotation(f, lower_back) = Eigen::Quaterniond(
          Eigen::AngleAxisd(mocap::DegToRad(20) * std::sin(0.2 * f), Vector3d::UnitX()));
    }
  }
  mocap::RetargetReport r;
  mocap::Retarget(cmu.skeleton, cmu.motion, {}, &r);
  ASSERT_EQ(r.shape_fitted.size(), 1u);
  EXPECT_EQ(r.shape_fitted[0].rfind("Hips: fitted to the source's own shape", 0), 0u);
  const auto& ul = r.joints[mocap::mocap21::LeftUpperLeg - 1];
  const auto& spine = r.joints[mocap::mocap21::Spine - 1];
  EXPECT_LT(ul.worst_deg, 4.0);
  EXPECT_GT(spine.worst_deg, 10.0);
  // Rigid sources are not shape-fitted.
  mocap::RetargetReport rigid;
  mocap::Retarget(full.skeleton, full.motion, {}, &rigid);
  EXPECT_TRUE(rigid.shape_fitted.empty());
  EXPECT_LT(rigid.worst_deg, 1e-4);
}

// Every human skeleton family of the corpus maps without a map file, and with rest-pose
// differences taken out its UpperLeg bones follow the source within 5 degrees.
TEST(Retarget, CorpusFamiliesMapAndTheirHipsAlign) {
  MOCAP_REQUIRE_DATA(mocap_test::CorpusDir(), "BVH corpus");
  struct Case {
    const char* file;
    const char* preset;
    int synthesized;
    double upper_leg_worst;  // the bound where it sets one, else a regression bound
  };
  const Case cases[] = {
      {"assimp/01_01.bvh", "cmu", 0, 5},
      {"assimp/Boxing_Toes.bvh", "by-meaning", 0, 5},
      {"bvh11/131_01.bvh", "cmu-3dsmax", 0, 5},
      {"bvh11/sample.bvh", "cmu-3dsmax", 2, 5},
      {"bvh_python_20tab/test_freebvh.bvh", "mixamo", 0, 5},
      {"bvh_python_20tab/test_mocapbank.bvh", "cmu-3dsmax", 2, 5},
      {"bvh_toolbox/source__walk01.bvh", "cmu", 2, 5},
      {"deep_motion_editing/data__xia_test__angry_13_000.bvh", "xia", 0, 5},
      {"deep_motion_editing/data__xia_test__old_13_000.bvh", "xia", 0, 5},
      {"ammr/BVH_Xsens__S02_Trial01.bvh", "xsens-mvn", 0, 5},
      {"pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh", "by-meaning", 2, 5},
      {"zzzark_semi_mst/content__walk.bvh", "zzzark", 0, 5},
      {"fairmotion/fairmotion__tasks__pfnn__motion__pfnn_hierarchy.bvh", "xia", 0, 5},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(mocap_test::CorpusDir() + "/" + c.file), &s, &m);
    mocap::RetargetReport r;
    ASSERT_NO_THROW(mocap::Retarget(s, m, {}, &r));
    EXPECT_EQ(r.preset, c.preset);
    EXPECT_EQ(static_cast<int>(r.synthesized.size()), c.synthesized);
    for (int j : {mocap::mocap21::LeftUpperLeg, mocap::mocap21::RightUpperLeg}) {
      EXPECT_LE(r.joints[j - 1].worst_deg, c.upper_leg_worst) << r.joints[j - 1].joint;
      EXPECT_GT(r.joints[j - 1].rest_deg, 5.0);  // the proportions do differ
    }
    EXPECT_LE(r.mean_deg, 3.0);
  }
  // Not a human: refused, naming what is missing.
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(
      mocap::ReadBvhFile(mocap_test::CorpusDir() + "/fairmotion/sinusoidal.bvh"), &s, &m);
  try {
    mocap::Retarget(s, m);
    ADD_FAILURE() << "a three-bone chain retargeted";
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("matching joint names by meaning finds no Hips"),
              std::string::npos)
        << e.what();
  }
}

// Every corpus clip that maps comes out standing on mocap21 (Y up), whatever its own up axis
// and however far it leans: its figure height is most of the canonical skeleton's. A stooped
// elderly walk (zzzark style__OLD-2, its head further ahead of the hips than above them) was
// once read as Z-up and written lying down.
TEST(Retarget, EveryCorpusClipComesOutStanding) {
  const auto files = mocap_test::CorpusFiles();
  MOCAP_REQUIRE_DATA(files, "the BVH corpus");
  const mocap::Skeleton canon = mocap::TargetSkeleton(mocap::RetargetTarget::Mocap21);
  mocap::Motion rest = mocap::Motion::Zero(1, canon.num_joints(), 1.0);
  for (int j = 0; j < canon.num_joints(); ++j) {
    rest.rotation(0, j).setIdentity();
    rest.translation(0, j) = canon.offsets[j];
  }
  const double standing = mocap::FigureHeight(canon, rest);
  ASSERT_GT(standing, 1.0);  // metres, the rest pose stands
  int mapped = 0;
  double lowest = 1e9;
  std::string lowest_file;
  for (const auto& f : files) {
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(f), &s, &m);
    if (m.num_frames == 0) continue;
    mocap::Motion out;
    try {
      out = mocap::Retarget(s, m);
    } catch (const mocap::Error&) {
      continue;
    }
    ++mapped;
    const double ratio = mocap::FigureHeight(canon, out) / standing;
    if (ratio < lowest) {
      lowest = ratio;
      lowest_file = f;
    }
    EXPECT_GT(ratio, 0.75) << f;
  }
  EXPECT_GE(mapped, 40);
  std::printf("lowest standing ratio %.3f (%s)\n", lowest, lowest_file.c_str());
}

TEST(Retarget, CliJsonNamesTheMapAndWhatWasSynthesized) {
  const Source full = Walk();
  const Source noToes = Rename(full, {{"LeftToes", ""}, {"RightToes", ""}});
  const std::string dir = mocap_test::TempDir("retarget-cli");
  mocap::WriteBvhFile(mocap::FromSkeletonMotion(noToes.skeleton, noToes.motion), dir + "/in.bvh");
  std::string text;
  ASSERT_EQ(mocap_test::Run(mocap_test::MocapBinary() + " retarget --json " + dir + "/in.bvh " +
                                dir + "/out.bvh",
                            &text, false),
            0)
      << text;
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["preset"], "mocap21");
  EXPECT_TRUE(j["map"]["LeftToes"].is_null());
  EXPECT_EQ(j["map"]["LeftFoot"], "LeftFoot");
  ASSERT_EQ(j["synthesized"].size(), 2u);
  EXPECT_NE(j["synthesized"][1].get<std::string>().find("RightToes"), std::string::npos);
  EXPECT_EQ(j["joints"][mocap::mocap21::LeftToes - 1]["synthesized"], true);
  EXPECT_LT(j["worst_deg"].get<double>(), 1e-4);
  ASSERT_EQ(
      mocap_test::Run(
          mocap_test::MocapBinary() + " retarget " + dir + "/in.bvh " + dir + "/out.bvh", &text),
      0);
  EXPECT_NE(text.find("synthesized LeftToes: no source joint"), std::string::npos) << text;
  EXPECT_NE(text.find("(synthesized)"), std::string::npos) << text;
}

}  // namespace
