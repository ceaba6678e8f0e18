//! The same products natively, one JSON line each (gemm runs its AVX2 + FMA kernels here).

use wasm_matmul_bench::products;

fn main() {
    for (views, m, k, n) in wasm_matmul_bench_shapes() {
        for (kernel, name) in [(0, "gemm"), (1, "lanes4x8")] {
            let reps = (2_000_000_000 / (2 * m * k * n)).max(1);
            products(kernel, views, m, k, n, 1);
            let start = std::time::Instant::now();
            std::hint::black_box(products(kernel, views, m, k, n, reps));
            let seconds = start.elapsed().as_secs_f64();
            let gflops = 2.0 * (m * k * n * reps) as f64 / seconds / 1e9;
            println!(
                "{{\"target\":\"native\",\"kernel\":\"{name}\",\"views\":{views},\"m\":{m},\"k\":{k},\"n\":{n},\"gflops\":{gflops:.2}}}"
            );
        }
    }
}

/// The CNN's products per sample: each layer's forward `W (C_out × K) · col (K × P)`,
/// weight gradient `g (C_out × P) · colᵀ (P × K)` and input gradient `Wᵀ (K × C_out) · g`,
/// each with its operands' views (see [`products`]).
fn wasm_matmul_bench_shapes() -> Vec<(u32, usize, usize, usize)> {
    let layers = [(75, 1064), (800, 204), (512, 35)];
    let mut shapes = Vec::new();
    for (k, p) in layers {
        shapes.extend([(0, 32, k, p), (1, 32, p, k), (2, k, 32, p)]);
    }
    shapes
}
