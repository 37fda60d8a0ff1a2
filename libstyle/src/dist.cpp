// c10d/Gloo behind style::Group. This is the only file that sees torch's distributed headers
// (Torch's CMake targets define USE_C10D_GLOO; Debian's libtorch is built with Gloo).
#include "dist.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mocap/error.h"

namespace style {

struct Group::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
  double timeout_s = 60;
};

namespace {

// c10::Error's what() carries a C++ backtrace; the first line says what happened.
std::string Reason(const std::exception& e) {
  if (const auto* c = dynamic_cast<const c10::Error*>(&e)) return c->what_without_backtrace();
  return e.what();
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

std::string Where(const DistOptions& o) {
  return "rank " + std::to_string(o.rank) + " of " + std::to_string(o.world) + " (master " +
         o.master_addr + ":" + std::to_string(o.master_port) + ")";
}

}  // namespace

Group::Group(const DistOptions& o) {
  if (!o.enabled || o.world <= 1) return;
  o.Validate();
  rank_ = o.rank;
  world_ = o.world;
  impl_ = std::make_unique<Impl>();
  impl_->timeout_s = o.timeout_s;
  const auto timeout =
      std::chrono::milliseconds(static_cast<std::int64_t>(o.timeout_s * 1000.0 + 0.5));
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<std::uint16_t>(o.master_port);
    so.isServer = o.rank == 0;
    so.numWorkers = static_cast<std::size_t>(o.world);
    so.waitWorkers = true;
    so.timeout = timeout;
    impl_->store = c10::make_intrusive<c10d::TCPStore>(o.master_addr, so);
    auto opts = c10d::ProcessGroupGloo::Options::create(timeout);
    // The interface Gloo binds to: GLOO_SOCKET_IFNAME as in PyTorch, the loopback address for a
    // local run, else the address this machine's hostname resolves to.
    const char* ifname = std::getenv("GLOO_SOCKET_IFNAME");
    if (ifname && *ifname)
      opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
    else if (o.master_addr == "127.0.0.1" || o.master_addr == "localhost")
      opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      opts->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    opts->threads = 1;
    impl_->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, o.rank, o.world, opts);
  } catch (const std::exception& e) {
    throw mocap::Error("distributed training, " + Where(o) + ": could not form the group within " +
                       Seconds(o.timeout_s) + ": " + Reason(e));
  }
}

Group::~Group() = default;

namespace {

void Wait(const c10::intrusive_ptr<c10d::Work>& work, int rank, double timeout_s, const char* what,
          double* seconds) {
  const auto start = std::chrono::steady_clock::now();
  try {
    work->wait();
    *seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } catch (const std::exception& e) {
    throw mocap::Error("distributed training, rank " + std::to_string(rank) + ": " + what +
                       " failed: a peer stopped or did not answer within " + Seconds(timeout_s) +
                       " (" + Reason(e) + ")");
  }
}

}  // namespace

void Group::AllReduceSum(torch::Tensor& t) {
  if (!active()) return;
  std::vector<at::Tensor> v{t};
  Wait(impl_->pg->allreduce(v), rank_, impl_->timeout_s, "all-reduce", &seconds_);
}

void Group::AllReduceSum(std::vector<double>& v) {
  if (!active() || v.empty()) return;
  auto t = torch::from_blob(v.data(), {static_cast<std::int64_t>(v.size())}, torch::kFloat64);
  AllReduceSum(t);  // in place, in v's memory
}

Group::RootComparison Group::CompareWithRoot(std::int64_t v) {
  RootComparison c;
  c.root = v;
  if (!active()) return c;
  auto root = torch::tensor({v}, torch::kLong);
  Broadcast(root);
  c.root = root.item<std::int64_t>();
  std::vector<double> differ = {c.root != v ? 1.0 : 0.0};
  AllReduceSum(differ);
  c.differing = static_cast<int>(differ[0]);
  return c;
}

void Group::Broadcast(torch::Tensor& t) {
  if (!active()) return;
  std::vector<at::Tensor> v{t};
  c10d::BroadcastOptions bo;
  bo.rootRank = 0;
  Wait(impl_->pg->broadcast(v, bo), rank_, impl_->timeout_s, "broadcast", &seconds_);
}

void Group::AllReduceGradients(const std::vector<torch::Tensor>& parameters) {
  if (!active()) return;
  std::vector<torch::Tensor> grads;
  for (const auto& p : parameters) {
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad().flatten());
  }
  auto flat = torch::cat(grads);
  AllReduceSum(flat);
  std::int64_t at = 0;
  for (const auto& p : parameters) {
    const auto n = p.numel();
    p.mutable_grad().copy_(flat.slice(0, at, at + n).view_as(p));
    at += n;
  }
}

void Group::BroadcastTensors(const std::vector<torch::Tensor>& tensors) {
  if (!active() || tensors.empty()) return;
  torch::NoGradGuard guard;
  std::vector<torch::Tensor> parts;
  for (const auto& t : tensors) parts.push_back(t.detach().flatten().to(torch::kFloat64));
  auto flat = torch::cat(parts);
  Broadcast(flat);
  std::int64_t at = 0;
  for (const auto& t : tensors) {
    const auto n = t.numel();
    t.detach().copy_(flat.slice(0, at, at + n).view_as(t).to(t.scalar_type()));
    at += n;
  }
}

}  // namespace style
