//! A prototype for issue 41, not the engine: the continuity sum (3.9) of a 3D cloud at h = dx
//! over today's layout (half pair lists with the factor f_ij stored, four pairs at a time,
//! gathered and scattered point by point) against 1 x 4 cluster pairs (a point against four
//! contiguous points of a cluster, the distance, the mask and the factor computed in the lanes,
//! the cluster's four sums added as one vector). One thread; the best of 15 rounds each, the
//! timings interleaved round by round; the two sums compared. docs/performance.md, "What a new pair order
//! can give in 3D".
//!
//!     cargo bench --bench cluster_pairs

#[cfg(target_arch = "x86_64")]
mod proto {
    use std::arch::x86_64::*;
    use std::time::Instant;

    /// h = 1 (the spacing), support 2: Wendland C2's gradient factor up to its scale.
    const SUPPORT2: f64 = 4.0;
    const SCALE: f64 = -1.5;
    const FAR: f64 = 1.0e30;

    struct Cloud {
        pos: Vec<[f64; 3]>,
        vel: Vec<[f64; 3]>,
        vol: Vec<f64>,
    }

    /// A fixed LCG in [0, 1).
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// An n^3 lattice of spacing 1 jittered by +-`jitter`, or (`jitter` < 0) n^3 uniform points.
    fn cloud(n: usize, jitter: f64) -> Cloud {
        let mut s = 12345u64;
        let mut pos = Vec::new();
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    let p = if jitter >= 0.0 {
                        [x, y, z].map(|c| c as f64 + 0.5 + jitter * (2.0 * lcg(&mut s) - 1.0))
                    } else {
                        [0; 3].map(|_| n as f64 * lcg(&mut s))
                    };
                    pos.push(p);
                }
            }
        }
        let vel = pos
            .iter()
            .map(|_| [0; 3].map(|_| 2.0 * lcg(&mut s) - 1.0))
            .collect();
        let vol = pos.iter().map(|_| 1.0 + 0.01 * lcg(&mut s)).collect();
        Cloud { pos, vel, vol }
    }

    fn factor(r2: f64) -> f64 {
        let a = (1.0 - 0.5 * r2.sqrt()).max(0.0);
        SCALE * a * a * a
    }

    /// Points sorted by cells of side `cell` (x fastest), returned with the cells' starts.
    fn sort_by_cells(c: &Cloud, cell: [f64; 3], n: usize) -> (Cloud, Vec<usize>, [usize; 3]) {
        let dims = cell.map(|s| (n as f64 / s).ceil() as usize);
        let key = |p: &[f64; 3]| {
            let k = [0, 1, 2].map(|a| ((p[a] / cell[a]) as usize).min(dims[a] - 1));
            (k[2] * dims[1] + k[1]) * dims[0] + k[0]
        };
        let mut order: Vec<usize> = (0..c.pos.len()).collect();
        order.sort_by_key(|&i| (key(&c.pos[i]), i));
        let mut start = vec![0usize; dims[0] * dims[1] * dims[2] + 1];
        for &i in &order {
            start[key(&c.pos[i]) + 1] += 1;
        }
        for k in 1..start.len() {
            start[k] += start[k - 1];
        }
        let sorted = Cloud {
            pos: order.iter().map(|&i| c.pos[i]).collect(),
            vel: order.iter().map(|&i| c.vel[i]).collect(),
            vol: order.iter().map(|&i| c.vol[i]).collect(),
        };
        (sorted, start, dims)
    }

    /// Today's layout: for each point the points after it within the support (cells of side 2,
    /// the forward half), CSR, with f_ij.
    struct HalfLists {
        offsets: Vec<u32>,
        second: Vec<u32>,
        factor: Vec<f64>,
        candidates: usize,
    }

    fn half_lists(c: &Cloud, start: &[usize], dims: [usize; 3]) -> HalfLists {
        let mut out = HalfLists {
            offsets: vec![0],
            second: Vec::new(),
            factor: Vec::new(),
            candidates: 0,
        };
        let cell_of = |k: [usize; 3]| (k[2] * dims[1] + k[1]) * dims[0] + k[0];
        for cz in 0..dims[2] {
            for cy in 0..dims[1] {
                for cx in 0..dims[0] {
                    let own = cell_of([cx, cy, cz]);
                    for i in start[own]..start[own + 1] {
                        let pi = c.pos[i];
                        for dz in -1i64..=1 {
                            for dy in -1i64..=1 {
                                for dx in -1i64..=1 {
                                    if (dz, dy, dx) < (0, 0, 0) {
                                        continue;
                                    }
                                    let k = [cx as i64 + dx, cy as i64 + dy, cz as i64 + dz];
                                    if (0..3).any(|a| k[a] < 0 || k[a] >= dims[a] as i64) {
                                        continue;
                                    }
                                    let cell = cell_of(k.map(|v| v as usize));
                                    let from = if cell == own { i + 1 } else { start[cell] };
                                    for j in from..start[cell + 1] {
                                        out.candidates += 1;
                                        let pj = c.pos[j];
                                        let r2 =
                                            (0..3).map(|a| (pi[a] - pj[a]).powi(2)).sum::<f64>();
                                        if r2 < SUPPORT2 {
                                            out.second.push(j as u32);
                                            out.factor.push(factor(r2));
                                        }
                                    }
                                }
                            }
                        }
                        out.offsets.push(out.second.len() as u32);
                    }
                }
            }
        }
        out
    }

    #[target_feature(enable = "avx2")]
    unsafe fn set4(f: impl Fn(usize) -> f64) -> __m256d {
        _mm256_set_pd(f(3), f(2), f(1), f(0))
    }

    /// The sum over the half lists as the engine takes it: four pairs at a time, j gathered by
    /// scalar loads, r_ji from the positions, each lane's terms added point by point.
    #[target_feature(enable = "avx2")]
    unsafe fn sum_lists(c: &Cloud, l: &HalfLists, out: &mut [f64]) {
        out.fill(0.0);
        let n = c.pos.len();
        for i in 0..n {
            let (a, b) = (l.offsets[i] as usize, l.offsets[i + 1] as usize);
            let pi = c.pos[i];
            let ui = c.vel[i];
            let vi = _mm256_set1_pd(c.vol[i]);
            let mut own = 0.0;
            let mut s = a;
            while s < b {
                let used = (b - s).min(4);
                let j = |k: usize| *l.second.get_unchecked(s + k.min(used - 1)) as usize;
                let f = set4(|k| *l.factor.get_unchecked(s + k.min(used - 1)));
                let mut d = _mm256_setzero_pd();
                for ax in 0..3 {
                    let r = _mm256_sub_pd(
                        set4(|k| c.pos.get_unchecked(j(k))[ax]),
                        _mm256_set1_pd(pi[ax]),
                    );
                    let du = _mm256_sub_pd(
                        set4(|k| c.vel.get_unchecked(j(k))[ax]),
                        _mm256_set1_pd(ui[ax]),
                    );
                    d = _mm256_add_pd(d, _mm256_mul_pd(du, _mm256_mul_pd(r, f)));
                }
                let to_i = _mm256_mul_pd(set4(|k| *c.vol.get_unchecked(j(k))), d);
                let to_j = _mm256_mul_pd(vi, d);
                let (mut ti, mut tj) = ([0.0; 4], [0.0; 4]);
                _mm256_storeu_pd(ti.as_mut_ptr(), to_i);
                _mm256_storeu_pd(tj.as_mut_ptr(), to_j);
                for k in 0..used {
                    own += ti[k];
                    *out.get_unchecked_mut(j(k)) += tj[k];
                }
                s += 4;
            }
            out[i] += own;
        }
    }

    /// Clusters of four points, cell by cell (cells of side 2 x 2 x 1 hold about four), padded
    /// with points far away; SoA by component.
    struct Clusters {
        x: [Vec<f64>; 3],
        u: [Vec<f64>; 3],
        vol: Vec<f64>,
        /// The cloud's point in each slot (u32::MAX: padding).
        point: Vec<u32>,
        lo: Vec<[f64; 3]>,
        hi: Vec<[f64; 3]>,
        /// For each slot, the clusters after its own that come within the support of the point.
        offsets: Vec<u32>,
        list: Vec<u32>,
    }

    fn clusters(c: &Cloud, n: usize) -> Clusters {
        let (sorted, start, dims) = sort_by_cells(c, [2.0, 2.0, 1.0], n);
        let mut cl = Clusters {
            x: Default::default(),
            u: Default::default(),
            vol: Vec::new(),
            point: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
            offsets: vec![0],
            list: Vec::new(),
        };
        // The slots of each cell's clusters.
        let mut cell_clusters = vec![(0usize, 0usize); start.len() - 1];
        let _ = &sorted;
        for cell in 0..start.len() - 1 {
            let first = cl.point.len() / 4;
            let pts = start[cell]..start[cell + 1];
            let count = pts.len().div_ceil(4) * 4;
            for k in 0..count {
                let p = pts.start + k;
                let real = p < pts.end;
                for a in 0..3 {
                    cl.x[a].push(if real { sorted.pos[p][a] } else { FAR });
                    cl.u[a].push(if real { sorted.vel[p][a] } else { 0.0 });
                }
                cl.vol.push(if real { sorted.vol[p] } else { 0.0 });
                cl.point.push(if real { p as u32 } else { u32::MAX });
            }
            cell_clusters[cell] = (first, cl.point.len() / 4);
        }
        let nc = cl.point.len() / 4;
        for k in 0..nc {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for s in 4 * k..4 * k + 4 {
                if cl.point[s] != u32::MAX {
                    for a in 0..3 {
                        lo[a] = lo[a].min(cl.x[a][s]);
                        hi[a] = hi[a].max(cl.x[a][s]);
                    }
                }
            }
            cl.lo.push(lo);
            cl.hi.push(hi);
        }
        let cell_of = |k: [usize; 3]| (k[2] * dims[1] + k[1]) * dims[0] + k[0];
        for cz in 0..dims[2] {
            for cy in 0..dims[1] {
                for cx in 0..dims[0] {
                    let own = cell_of([cx, cy, cz]);
                    let (a, b) = cell_clusters[own];
                    for ci in a..b {
                        for s in 4 * ci..4 * ci + 4 {
                            if cl.point[s] != u32::MAX {
                                let p = [0, 1, 2].map(|ax| cl.x[ax][s]);
                                for dz in -2i64..=2 {
                                    for dy in -1i64..=1 {
                                        for dx in -1i64..=1 {
                                            let k =
                                                [cx as i64 + dx, cy as i64 + dy, cz as i64 + dz];
                                            if (0..3)
                                                .any(|ax| k[ax] < 0 || k[ax] >= dims[ax] as i64)
                                            {
                                                continue;
                                            }
                                            let (ja, jb) =
                                                cell_clusters[cell_of(k.map(|v| v as usize))];
                                            for cj in ja.max(ci)..jb {
                                                let (lo, hi) = (cl.lo[cj], cl.hi[cj]);
                                                let gap2: f64 = (0..3)
                                                    .map(|ax| {
                                                        (lo[ax] - p[ax])
                                                            .max(p[ax] - hi[ax])
                                                            .max(0.0)
                                                            .powi(2)
                                                    })
                                                    .sum();
                                                if gap2 < SUPPORT2 {
                                                    cl.list.push(cj as u32);
                                                }
                                            }
                                        }
                                    }
                                }
                            }
                            cl.offsets.push(cl.list.len() as u32);
                        }
                    }
                }
            }
        }
        cl
    }

    /// The sum over 1 x 4 cluster pairs: the point's sum in lanes, added up once at its end; the
    /// cluster's four sums loaded, added and stored as one vector.
    #[target_feature(enable = "avx2")]
    unsafe fn sum_clusters(cl: &Clusters, out: &mut [f64]) {
        out.fill(0.0);
        let support2 = _mm256_set1_pd(SUPPORT2);
        let (one, half, scale) = (
            _mm256_set1_pd(1.0),
            _mm256_set1_pd(0.5),
            _mm256_set1_pd(SCALE),
        );
        let zero = _mm256_setzero_pd();
        let lane = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
        for s in 0..cl.point.len() {
            if cl.point[s] == u32::MAX {
                continue;
            }
            let own_cluster = s / 4;
            let p = [0, 1, 2].map(|a| _mm256_set1_pd(cl.x[a][s]));
            let u = [0, 1, 2].map(|a| _mm256_set1_pd(cl.u[a][s]));
            let vi = _mm256_set1_pd(cl.vol[s]);
            let after = _mm256_set1_pd((s % 4) as f64);
            let mut acc = zero;
            for &cj in &cl.list[cl.offsets[s] as usize..cl.offsets[s + 1] as usize] {
                let base = 4 * cj as usize;
                let mut r = [zero; 3];
                let mut r2 = zero;
                for a in 0..3 {
                    r[a] = _mm256_sub_pd(_mm256_loadu_pd(cl.x[a].as_ptr().add(base)), p[a]);
                    r2 = _mm256_add_pd(r2, _mm256_mul_pd(r[a], r[a]));
                }
                let mut mask = _mm256_cmp_pd::<_CMP_LT_OQ>(r2, support2);
                if cj as usize == own_cluster {
                    mask = _mm256_and_pd(mask, _mm256_cmp_pd::<_CMP_GT_OQ>(lane, after));
                }
                let q = _mm256_sqrt_pd(r2);
                let a = _mm256_max_pd(_mm256_sub_pd(one, _mm256_mul_pd(half, q)), zero);
                let f = _mm256_and_pd(
                    _mm256_mul_pd(scale, _mm256_mul_pd(a, _mm256_mul_pd(a, a))),
                    mask,
                );
                let mut d = zero;
                for ax in 0..3 {
                    let du = _mm256_sub_pd(_mm256_loadu_pd(cl.u[ax].as_ptr().add(base)), u[ax]);
                    d = _mm256_add_pd(d, _mm256_mul_pd(du, _mm256_mul_pd(r[ax], f)));
                }
                acc = _mm256_add_pd(
                    acc,
                    _mm256_mul_pd(_mm256_loadu_pd(cl.vol.as_ptr().add(base)), d),
                );
                let w = out.as_mut_ptr().add(base);
                _mm256_storeu_pd(w, _mm256_add_pd(_mm256_loadu_pd(w), _mm256_mul_pd(vi, d)));
            }
            let mut lanes = [0.0; 4];
            _mm256_storeu_pd(lanes.as_mut_ptr(), acc);
            out[s] += (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
        }
    }

    #[target_feature(enable = "avx2")]
    unsafe fn factors_in_place(values: &mut [f64]) {
        for v in values {
            *v = factor(*v);
        }
    }

    /// Rounds of each timing.
    const ROUNDS: usize = 15;

    fn timed(f: impl FnOnce()) -> f64 {
        let t = Instant::now();
        f();
        t.elapsed().as_secs_f64()
    }

    pub fn run() {
        if !is_x86_feature_detected!("avx2") {
            println!("cluster_pairs: this processor has no AVX2");
            return;
        }
        let n = 40; // 64,000 points, about surf_board_3d's 60,206
        for (label, jitter) in [
            ("lattice +-0.15", 0.15),
            ("lattice +-0.4", 0.4),
            ("uniform random", -1.0),
        ] {
            let raw = cloud(n, jitter);
            let (c, start, dims) = sort_by_cells(&raw, [2.0; 3], n);
            let t = Instant::now();
            let lists = half_lists(&c, &start, dims);
            let build_lists = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let cl = clusters(&raw, n);
            let build_clusters = t.elapsed().as_secs_f64();
            let pairs = lists.second.len();
            let lanes = 4 * cl.list.len();
            let mut a = vec![0.0; c.pos.len()];
            let mut b = vec![0.0; cl.point.len()];
            // What the list build spends on the kept pairs' factors, charged to the lists: the
            // scan leaves |r|^2 of each kept pair (its test computes it), replaced by the factor
            // in place (as the engine's build does).
            let mut r2 = vec![0.0; pairs];
            for i in 0..c.pos.len() {
                let (s0, s1) = (lists.offsets[i] as usize, lists.offsets[i + 1] as usize);
                let pi = c.pos[i];
                for (slot, &j) in r2[s0..s1].iter_mut().zip(&lists.second[s0..s1]) {
                    let pj = c.pos[j as usize];
                    *slot = (0..3).map(|ax| (pi[ax] - pj[ax]).powi(2)).sum::<f64>();
                }
            }
            let mut work = r2.clone();
            // The three timed in turn, round by round; the best round of each.
            let (mut ta, mut tf, mut tb) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
            for _ in 0..ROUNDS {
                ta = ta.min(timed(|| unsafe { sum_lists(&c, &lists, &mut a) }));
                tf = tf.min(timed(|| {
                    work.copy_from_slice(&r2);
                    unsafe { factors_in_place(&mut work) };
                    std::hint::black_box(&work);
                }));
                tb = tb.min(timed(|| unsafe { sum_clusters(&cl, &mut b) }));
            }
            // The same sums, point by point: slot s of the clusters holds the cells-of-2x2x1
            // order, a different order from the lists'; compared by position.
            let mut by_pos: Vec<([u64; 3], f64)> = c
                .pos
                .iter()
                .zip(&a)
                .map(|(p, &v)| (p.map(f64::to_bits), v))
                .collect();
            by_pos.sort_by_key(|x| x.0);
            let mut worst = 0.0f64;
            let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (s, &sum) in b.iter().enumerate() {
                if cl.point[s] == u32::MAX {
                    continue;
                }
                let key = [0, 1, 2].map(|ax| cl.x[ax][s].to_bits());
                let k = by_pos.binary_search_by(|x| x.0.cmp(&key)).unwrap();
                worst = worst.max((by_pos[k].1 - sum).abs() / scale);
            }
            println!(
                "{label}: {} points, {:.1} half pairs/pt, {:.2} candidates/pair (cells 2h); \
                 clusters {} slots ({:.1} % padding), {:.2} lanes/pair; \
                 list sum {:.3} ms (+ its factors {:.3}), cluster sum {:.3} ms: x{:.2} (x{:.2}); \
                 builds (scalar, untuned) {:.0} / {:.0} ms; worst difference {:.1e} of the largest",
                c.pos.len(),
                pairs as f64 / c.pos.len() as f64,
                lists.candidates as f64 / pairs as f64,
                cl.point.len(),
                100.0 * (1.0 - c.pos.len() as f64 / cl.point.len() as f64),
                lanes as f64 / pairs as f64,
                ta * 1e3,
                tf * 1e3,
                tb * 1e3,
                ta / tb,
                (ta + tf) / tb,
                build_lists * 1e3,
                build_clusters * 1e3,
                worst,
            );
            assert!(
                worst < 1e-9,
                "the two sums differ: {worst:e} of the largest"
            );
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn main() {
    println!("cluster_pairs: an AVX2 prototype, x86-64 only");
}

#[cfg(target_arch = "x86_64")]
fn main() {
    proto::run();
}
