# GRU (and matmul) at 1 vs 2 intra-op threads: where do the threads go?
import sys, time, torch
torch.manual_seed(0)
def timeit(f, n=3):
    f(); best = 1e9
    for _ in range(n):
        t = time.perf_counter(); f(); best = min(best, time.perf_counter() - t)
    return best
gru = torch.nn.GRU(70, 100, num_layers=2, batch_first=True)
x = torch.randn(200, 60, 70)
a = torch.randn(1024, 1024)
e = torch.randn(200, 300)
for th in (1, 2):
    torch.set_num_threads(th)
    def step():
        gru.zero_grad(); y, _ = gru(x); y.sum().backward()
    def ew():
        for _ in range(200): torch.sigmoid(e).mul_(e)
    print("threads=%d gru_fwd_bwd_s=%.3f mm1024_gflops=%.1f elementwise_200x300_x200_ms=%.2f" % (
        th, timeit(step), 2 * 1024**3 / timeit(lambda: torch.mm(a, a)) / 1e9, 1000 * timeit(ew)))
