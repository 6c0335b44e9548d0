//! Neighbour search: a cell list producing full CSR pair lists (i→j and j→i both present).
//!
//! Cells are squares of the search radius; particles are binned by a counting sort, so each cell
//! holds its particles in ascending index order and every list comes out in ascending j. Pairs at
//! exactly the search radius are included (r² ≤ r_s²). Same-body and cross-body pairs go to separate
//! lists: the bulk terms loop over the first, contact over the second. Loops gather (each task
//! writes only particle i), so results do not depend on the thread count.

use super::tensor::Vec2;
use rayon::prelude::*;

/// Compressed sparse rows of neighbour indices: the neighbours of i are
/// `j()[offsets()[i]..offsets()[i + 1]]`, in ascending order.
///
/// The fields are private so that the list cannot change after it was made: `bound`, one past
/// its largest index, is found once when the list is made, and the pair loops that read the
/// fields of j without a bounds check rely on it every evaluation (scanning the indices there
/// was a serial pass over all pairs, four times a stage: ~6 % of the busier thread at two threads,
/// `reports/bench/README.md`, session 30).
#[derive(Clone, Debug, PartialEq)]
pub struct PairList {
    offsets: Vec<usize>,
    j: Vec<u32>,
    bound: usize,
}

impl Default for PairList {
    fn default() -> Self {
        PairList::from_rows(vec![0], Vec::new())
    }
}

impl PairList {
    /// A list from its row offsets (`offsets[0] = 0`, non-decreasing, last = `j.len()`) and its
    /// neighbour indices.
    ///
    /// # Panics
    /// If the offsets do not describe `j` (a bug in the search that made them).
    pub fn from_rows(offsets: Vec<usize>, j: Vec<u32>) -> Self {
        assert!(
            offsets.first() == Some(&0)
                && offsets.last() == Some(&j.len())
                && offsets.par_windows(2).all(|w| w[0] <= w[1]),
            "pair-list offsets that do not describe the pairs"
        );
        // In parallel: a list is made every few steps, and a serial scan of its ~300 k pairs
        // left the other threads idle (the maximum is exact, so the bound is the same).
        let bound = j.par_iter().copied().max().map_or(0, |j| j as usize + 1);
        PairList { offsets, j, bound }
    }

    /// Index range of the pairs of particle i.
    #[inline]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// Row offsets: the pairs of particle i are `offsets()[i]..offsets()[i + 1]`.
    #[inline]
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// Neighbour index of every pair.
    #[inline]
    pub fn j(&self) -> &[u32] {
        &self.j
    }

    /// Number of particles the list has rows for.
    pub fn particles(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Whether every neighbour index is below `n` (what the loops that read the fields of j
    /// without a bounds check rely on; O(1): the bound was found when the list was made).
    #[inline]
    pub fn indices_below(&self, n: usize) -> bool {
        self.bound <= n
    }

    /// Number of (directed) pairs.
    pub fn len(&self) -> usize {
        self.j.len()
    }

    pub fn is_empty(&self) -> bool {
        self.j.is_empty()
    }
}

/// Pair lists of one neighbour search.
#[derive(Clone, Debug, Default)]
pub struct Neighbours {
    /// Pairs within one body.
    pub same: PairList,
    /// Pairs between particles of different bodies.
    pub cross: PairList,
    /// Axisymmetric plans only: same-body pairs (i, j) whose j is taken at its mirror image
    /// (−x_j, y_j) across the axis, within the search radius of i (j = i included). They complete
    /// the kernel support of particles near the axis, as mirrored ghosts would, without storing
    /// ghosts: a loop reads j's fields and mirrors them (`tensor::mirror`).
    pub mirror: Option<PairList>,
    /// Search radius used (m).
    pub radius: f64,
}

/// Chunk of particles handled by one task during a build.
const CHUNK: usize = 512;

impl Neighbours {
    /// All pairs with |x_i − x_j| ≤ `radius`, split by whether `body[i] == body[j]`.
    pub fn build(x: &[Vec2], body: &[u32], radius: f64) -> Self {
        let n = x.len();
        if n == 0 {
            return Neighbours { same: PairList::default(), cross: PairList::default(), mirror: None, radius };
        }
        // The bounding box and the cells in parallel (min, max and the cells are exact, so the
        // lists are the same at any thread count).
        let (lo, hi) = x.par_iter().map(|p| (*p, *p)).reduce(|| (x[0], x[0]), |a, b| (a.0.inf(&b.0), a.1.sup(&b.1)));
        let inv = 1.0 / radius;
        let nx = (((hi.x - lo.x) * inv).floor() as usize) + 1;
        let ny = (((hi.y - lo.y) * inv).floor() as usize) + 1;
        let cell_of = |p: &Vec2| -> (usize, usize) {
            let cx = (((p.x - lo.x) * inv).floor() as usize).min(nx - 1);
            let cy = (((p.y - lo.y) * inv).floor() as usize).min(ny - 1);
            (cx, cy)
        };
        // Counting sort of particle indices by cell.
        let mut start = vec![0usize; nx * ny + 1];
        let cells: Vec<(usize, usize)> = x.par_iter().map(cell_of).collect();
        for &(cx, cy) in &cells {
            start[cy * nx + cx + 1] += 1;
        }
        for k in 0..nx * ny {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut sorted = vec![0u32; n];
        for (i, &(cx, cy)) in cells.iter().enumerate() {
            let k = cy * nx + cx;
            sorted[fill[k]] = i as u32;
            fill[k] += 1;
        }
        let r2 = radius * radius;
        let chunks: Vec<(Vec<usize>, Vec<u32>, Vec<usize>, Vec<u32>)> = (0..n)
            .collect::<Vec<_>>()
            .par_chunks(CHUNK)
            .map(|idx| {
                let (mut same_n, mut same_j) = (Vec::with_capacity(idx.len()), Vec::new());
                let (mut cross_n, mut cross_j) = (Vec::with_capacity(idx.len()), Vec::new());
                let mut scratch: Vec<u32> = Vec::with_capacity(64);
                for &i in idx {
                    scratch.clear();
                    let (cx, cy) = cells[i];
                    for gy in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                        for gx in cx.saturating_sub(1)..=(cx + 1).min(nx - 1) {
                            let k = gy * nx + gx;
                            for &j in &sorted[start[k]..start[k + 1]] {
                                if j as usize != i && (x[i] - x[j as usize]).norm_squared() <= r2 {
                                    scratch.push(j);
                                }
                            }
                        }
                    }
                    scratch.sort_unstable();
                    let before = (same_j.len(), cross_j.len());
                    for &j in &scratch {
                        if body[j as usize] == body[i] { same_j.push(j) } else { cross_j.push(j) }
                    }
                    same_n.push(same_j.len() - before.0);
                    cross_n.push(cross_j.len() - before.1);
                }
                (same_n, same_j, cross_n, cross_j)
            })
            .collect();
        let (mut same, mut cross) = (Rows::with_capacity(n), Rows::with_capacity(n));
        for (sn, _, cn, _) in &chunks {
            same.append_counts(sn);
            cross.append_counts(cn);
        }
        // The pairs themselves copied in parallel, in chunk order.
        same.j.par_extend(chunks.par_iter().flat_map_iter(|c| c.1.iter().copied()));
        cross.j.par_extend(chunks.par_iter().flat_map_iter(|c| c.3.iter().copied()));
        Neighbours { same: same.finish(), cross: cross.finish(), mirror: None, radius }
    }

    /// [`Neighbours::build`] for an axisymmetric plan: the same lists, plus the mirrored pairs.
    /// The search runs once over the particles and the mirror images of those within `radius` of
    /// the axis (appended after them), and keeps, for every real particle, its real pairs as
    /// `build` does and its pairs with images (same body) as `mirror`.
    pub fn build_mirrored(x: &[Vec2], body: &[u32], radius: f64) -> Self {
        let n = x.len();
        let source: Vec<usize> = (0..n).filter(|&i| x[i].x < radius).collect();
        let mut xa = x.to_vec();
        xa.extend(source.iter().map(|&i| Vec2::new(-x[i].x, x[i].y)));
        let mut ba = body.to_vec();
        ba.extend(source.iter().map(|&i| body[i]));
        let all = Neighbours::build(&xa, &ba, radius);
        let (mut same, mut cross, mut mirror) =
            (Rows::with_capacity(n), Rows::with_capacity(n), Rows::with_capacity(n));
        for i in 0..n {
            // Lists are ascending in j, so images (j ≥ n) follow the real neighbours.
            for &j in &all.same.j[all.same.range(i)] {
                if (j as usize) < n { same.j.push(j) } else { mirror.j.push(source[j as usize - n] as u32) }
            }
            cross.j.extend(all.cross.j[all.cross.range(i)].iter().filter(|&&j| (j as usize) < n));
            same.end_row();
            cross.end_row();
            // A particle's own image has its own index in the search, so it is among them.
            mirror.end_row();
        }
        Neighbours { same: same.finish(), cross: cross.finish(), mirror: Some(mirror.finish()), radius }
    }

    /// Reference O(N²) search, for tests.
    pub fn brute_force(x: &[Vec2], body: &[u32], radius: f64) -> Self {
        let r2 = radius * radius;
        let (mut same, mut cross) = (Rows::with_capacity(x.len()), Rows::with_capacity(x.len()));
        for i in 0..x.len() {
            for j in 0..x.len() {
                if i != j && (x[i] - x[j]).norm_squared() <= r2 {
                    if body[i] == body[j] { same.j.push(j as u32) } else { cross.j.push(j as u32) }
                }
            }
            same.end_row();
            cross.end_row();
        }
        Neighbours { same: same.finish(), cross: cross.finish(), mirror: None, radius }
    }
}

/// A pair list while it is being filled, row by row.
struct Rows {
    offsets: Vec<usize>,
    j: Vec<u32>,
}

impl Rows {
    fn with_capacity(rows: usize) -> Self {
        let mut offsets = Vec::with_capacity(rows + 1);
        offsets.push(0);
        Rows { offsets, j: Vec::new() }
    }

    /// Close the current row: the pairs pushed since the last call are its pairs.
    fn end_row(&mut self) {
        self.offsets.push(self.j.len());
    }

    /// Append the offsets of whole rows from their pair counts (their pairs go to `j` apart).
    fn append_counts(&mut self, counts: &[usize]) {
        for &c in counts {
            self.offsets.push(self.offsets.last().unwrap() + c);
        }
    }

    fn finish(self) -> PairList {
        PairList::from_rows(self.offsets, self.j)
    }
}

/// Kernel values of a pair list at the current positions: `w[k]` and `grad_w[k]` = ∇_i W_ij for
/// the k-th pair (i, j) of the list.
#[derive(Clone, Debug, Default)]
pub struct PairKernel {
    pub w: Vec<f64>,
    pub grad_w: Vec<Vec2>,
}

impl PairKernel {
    /// Evaluate the kernel on every pair of `list` at positions `x`.
    pub fn compute(&mut self, list: &PairList, x: &[Vec2], kernel: &super::kernel::CubicSpline) {
        self.compute_with(list, x, kernel, |x| x);
    }

    /// Evaluate the kernel on the mirrored pairs of `list`: j at its image (−x_j, y_j).
    pub fn compute_mirrored(&mut self, list: &PairList, x: &[Vec2], kernel: &super::kernel::CubicSpline) {
        self.compute_with(list, x, kernel, super::tensor::mirror_vec);
    }

    fn compute_with(
        &mut self,
        list: &PairList,
        x: &[Vec2],
        kernel: &super::kernel::CubicSpline,
        image: impl Fn(Vec2) -> Vec2 + Sync,
    ) {
        let n = list.particles();
        self.w.resize(list.len(), 0.0);
        self.grad_w.resize(list.len(), Vec2::zeros());
        let w_chunks = split_by_rows(&mut self.w, &list.offsets, n);
        let g_chunks = split_by_rows(&mut self.grad_w, &list.offsets, n);
        let isa = crate::sph::lanes::Isa::detect();
        assert!(list.indices_below(x.len()), "a neighbour index beyond the particles");
        w_chunks.into_par_iter().zip(g_chunks).for_each(|((rows, w), (_, g))| {
            let base = list.offsets[rows.start];
            for i in rows {
                let range = list.range(i);
                let (w, g) =
                    (&mut w[range.start - base..range.end - base], &mut g[range.start - base..range.end - base]);
                let row = KernelRow { js: &list.j[range], x, x_i: x[i], kernel, image: &image };
                match isa {
                    crate::sph::lanes::Isa::Baseline => row.fill(w, g),
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: `Isa::detect` picks this only where the processor has AVX2.
                    crate::sph::lanes::Isa::Avx2 => unsafe { row.fill_avx2(w, g) },
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: as above, for AVX-512F.
                    crate::sph::lanes::Isa::Avx512 => unsafe { row.fill_avx512(w, g) },
                }
            }
        });
    }
}

/// The kernel values of one particle's row of pairs.
struct KernelRow<'a, F> {
    /// The row's neighbours, every one below `x.len()` (checked by the caller).
    js: &'a [u32],
    x: &'a [Vec2],
    x_i: Vec2,
    kernel: &'a super::kernel::CubicSpline,
    image: &'a F,
}

impl<F: Fn(Vec2) -> Vec2> KernelRow<'_, F> {
    /// Write W and ∇W of every pair of the row into `w` and `g` (a loop without branches over
    /// the pairs, with x_j gathered inside it, which the compiler vectorises; see `sph::lanes`).
    #[inline(always)]
    fn fill(&self, w: &mut [f64], g: &mut [Vec2]) {
        for ((&j, w), g) in self.js.iter().zip(w.iter_mut()).zip(g.iter_mut()) {
            // SAFETY: every j of the row is below x.len() (checked by `compute_with`).
            let x_j = unsafe { *self.x.get_unchecked(j as usize) };
            (*w, *g) = self.kernel.w_and_grad_selected(self.x_i - (self.image)(x_j));
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn fill_avx2(&self, w: &mut [f64], g: &mut [Vec2]) {
        self.fill(w, g)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn fill_avx512(&self, w: &mut [f64], g: &mut [Vec2]) {
        self.fill(w, g)
    }
}

/// Split a per-pair array into disjoint mutable pieces, one per chunk of rows, so that a parallel
/// loop over rows can write its pairs without locks.
pub fn split_by_rows<'a, T>(
    data: &'a mut [T],
    offsets: &[usize],
    n: usize,
) -> Vec<(std::ops::Range<usize>, &'a mut [T])> {
    let mut out = Vec::with_capacity(n / CHUNK + 1);
    let mut rest = data;
    let mut row = 0;
    while row < n {
        let end = (row + CHUNK).min(n);
        let len = offsets[end] - offsets[row];
        let (head, tail) = rest.split_at_mut(len);
        out.push((row..end, head));
        rest = tail;
        row = end;
    }
    out
}
