// Option sweeps behind the defaults in docs/frontend.md (not a test: prints numbers, asserts nothing).
//   features_frontend_sweep frames=21 [SYNTH=1 in the environment for the synthetic street] key=value ...
// For each consecutive pair: circular matches and the fraction whose triangulated point, moved by the true
// cur_from_prev, reprojects within 5 px (KITTI, whose ground truth is off by ~1.5 px) or 2 px (synthetic).
// pred=1 passes the true motion as prediction, pred=2 the previous pair's true motion (constant velocity).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <opencv2/imgcodecs.hpp>
#include "cforb/features/frontend.h"
#include "cforb/synth/synthetic_world.h"
#include "tests/features/kitti06.h"
using namespace cforb;
std::string DataRoot() { const char* e = std::getenv("CFORB_DATA_DIR"); return e ? e : "/work/shared/data"; }
std::vector<Eigen::Isometry3d> ReadPoses(const std::string& p) {
  std::ifstream in(p); std::string line; std::vector<Eigen::Isometry3d> out;
  while (std::getline(in, line)) { std::istringstream s(line); Eigen::Matrix<double,3,4,Eigen::RowMajor> m;
    for (int i=0;i<12;++i) s >> m.data()[i]; Eigen::Isometry3d T=Eigen::Isometry3d::Identity(); T.matrix().topRows<3>()=m; out.push_back(T);} return out; }
int main(int argc, char** argv) {
  FrontendOptions o;
  int frames = 10; int pred=0;
  for (int i=1;i<argc;++i){ std::string a=argv[i]; auto v=[&]{return std::atof(a.substr(a.find('=')+1).c_str());};
    if(a.rfind("frames=",0)==0) frames=v();
    else if(a.rfind("pred=",0)==0) pred=v();
    else if(a.rfind("desc=",0)==0) o.extractor.descriptor = v()? DescriptorType::kOrb: DescriptorType::kFreak;
    else if(a.rfind("brisk=",0)==0) { if (v()) o.extractor.detector = DetectorType::kBrisk; }
    else if(a.rfind("nfeat=",0)==0) o.extractor.orb_features=v();
    else if(a.rfind("levels=",0)==0) o.extractor.orb_levels=v();
    else if(a.rfind("fast=",0)==0) o.extractor.orb_fast_threshold=v();
    else if(a.rfind("cell=",0)==0) o.extractor.bucketing.cell_size=v();
    else if(a.rfind("per=",0)==0) o.extractor.bucketing.max_per_cell=v();
    else if(a.rfind("maxd=",0)==0) o.stereo.max_distance_fraction=v();
    else if(a.rfind("ratio=",0)==0) o.stereo.ratio=v();
    else if(a.rfind("mutual=",0)==0) o.stereo.mutual=v();
    else if(a.rfind("vert=",0)==0) o.stereo.max_vertical_px=v();
    else if(a.rfind("cmaxd=",0)==0) o.circular.max_distance_fraction=v();
    else if(a.rfind("win=",0)==0) o.circular.prev_left_window_half=o.circular.cur_right_window_half=v();
    else if(a.rfind("pwin=",0)==0) o.circular.predicted_window_half=v();
    else if(a.rfind("coarse=",0)==0) o.cascade_coarse_threshold=v();
    else if(a.rfind("bright=",0)==0) o.right_max_per_cell=v();
    else if(a.rfind("cratio=",0)==0) o.circular.ratio=v();
    else if(a.rfind("sub=",0)==0) o.stereo.subpixel_half_window=v();
    else if(a.rfind("par=",0)==0) o.parallel_left_right=v();
    else { fprintf(stderr,"bad %s\n",a.c_str()); return 1; } }
  StereoRig rig = cforb::testing::Kitti06Rig(DataRoot());
  auto poses = ReadPoses(DataRoot() + "/kitti/poses/06.txt");
  std::unique_ptr<SyntheticWorld> world;
  if (getenv("SYNTH")) { SynthOptions so; so.frames = frames; world.reset(new SyntheticWorld(so)); rig = world->Calibration().rig; poses = world->GroundTruth(); }
  StereoFrontend fe(o, rig);
  double sum_st=0,sum_c=0,sum_ok=0, minc=1e9, t_total=0, t_ex=0,t_st=0,t_ci=0, kp=0; int n=0; double minfrac=1; long hist[6]={0};
  for (int i=0;i<frames;++i){ char b[256];
    snprintf(b,256,(DataRoot() + "/kitti/sequences/06/image_0/%06d.png").c_str(),i); cv::Mat l=cv::imread(b,cv::IMREAD_GRAYSCALE);
    snprintf(b,256,(DataRoot() + "/kitti/sequences/06/image_1/%06d.png").c_str(),i); cv::Mat r=cv::imread(b,cv::IMREAD_GRAYSCALE);
    if (world) world->Render(i, &l, &r);
    std::optional<Eigen::Isometry3d> p; Eigen::Isometry3d gt = Eigen::Isometry3d::Identity();
    if (i>0) { gt = poses[i].inverse()*poses[i-1]; if (pred==1) p = gt; if (pred==2) p = i>1 ? poses[i-1].inverse()*poses[i-2] : Eigen::Isometry3d::Identity(); }
    auto out = fe.Process(l,r,p);
    if (i==0) continue;
    int ok=0; Eigen::Vector2d mean(0,0); for (auto& c: out.correspondences){ Eigen::Vector3d q=gt*c.point_in_prev; double L[2],R[2]; ProjectStereo(rig,q.data(),L,R);
      double e=std::max((Eigen::Vector2d(L[0],L[1])-c.left_in_cur).norm(),(Eigen::Vector2d(R[0],R[1])-c.right_in_cur).norm()); if(e<(world?2:5)) ok++; mean += Eigen::Vector2d(L[0],L[1])-c.left_in_cur; hist[e<1?0:e<2?1:e<3?2:e<5?3:e<10?4:5]++; }
    if(getenv("V")) printf("frame %d mean signed left err %.2f %.2f\n", i, mean.x()/out.correspondences.size(), mean.y()/out.correspondences.size());
    n++; sum_st+=out.stats.stereo_matches; sum_c+=out.correspondences.size(); sum_ok+=ok; minc=std::min<double>(minc,out.correspondences.size());
    minfrac=std::min(minfrac, out.correspondences.empty()?0.0: double(ok)/out.correspondences.size());
    kp+=out.stats.keypoints_left; t_total+=out.stats.ms_total; t_ex+=out.stats.ms_extract_wall; t_st+=out.stats.ms_stereo; t_ci+=out.stats.ms_circular; }
  printf("kpL %.0f stereo %.0f circ %.0f (min %.0f) ok(5px KITTI, 2px synth) %.0f frac %.3f (minfrac %.3f) | ms total %.2f extract %.2f stereo %.2f circ %.2f\n",
    kp/n,sum_st/n,sum_c/n,minc,sum_ok/n,sum_ok/sum_c,minfrac,t_total/n,t_ex/n,t_st/n,t_ci/n);
  printf("err hist <1 %ld <2 %ld <3 %ld <5 %ld <10 %ld >=10 %ld\n",hist[0],hist[1],hist[2],hist[3],hist[4],hist[5]);
}
