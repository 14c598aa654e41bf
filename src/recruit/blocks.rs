//! Splitting the coordinates into independent blocks.
//!
//! Two coordinates are coupled when some unknown has structural entries in both. The blocks are
//! the connected components of that relation over the coordinates that are not excluded. For a
//! separable criterion (see [`Criterion::is_separable`](super::Criterion::is_separable)) the
//! optimum of the whole problem is the union of the blocks' optima, because the objective is a
//! sum (or, for min/max strict, a lexicographic order) of per-unknown terms and the constraints
//! of different blocks share no unknown. [`Criterion::MinMaxAux`](super::Criterion::MinMaxAux)
//! couples all unknowns through its single β and [`Criterion::MinMax`](super::Criterion::MinMax)
//! is non-unique, so those are always solved whole.

use super::problem::{Frame, RecruitProblem};

/// One independent subsystem.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Block {
    /// Coordinates (rows), ascending.
    pub coordinates: Vec<usize>,
    /// Unknowns (columns), ascending.
    pub unknowns: Vec<usize>,
}

impl Block {
    /// Writes the block's values `local` (one per unknown, in block order) into the problem's
    /// vector `full` at the block's unknowns.
    pub(crate) fn scatter(&self, local: &[f64], full: &mut [f64]) {
        for (k, &j) in self.unknowns.iter().enumerate() {
            full[j] = local[k];
        }
    }
}

/// One block's data of one frame in activity units: `G = C N` (`m × n`, column-major), `τ` and
/// the activity bounds; filled by [`BlockData::load`] into reused buffers (the per-frame
/// shortcuts of every criterion start from it).
#[derive(Debug, Default, Clone)]
pub(crate) struct BlockData {
    /// Coordinates (rows) of the block.
    pub m: usize,
    /// Unknowns (columns) of the block.
    pub n: usize,
    /// `G` column-major: column k is `g[k m .. (k + 1) m]`.
    pub g: Vec<f64>,
    /// Right-hand side τ.
    pub tau: Vec<f64>,
    /// Lower bounds of the activities.
    pub lo: Vec<f64>,
    /// Upper bounds of the activities (`+∞` without the upper bound).
    pub hi: Vec<f64>,
}

impl BlockData {
    /// Column `g_k`.
    #[inline]
    pub fn col(&self, k: usize) -> &[f64] {
        &self.g[k * self.m..(k + 1) * self.m]
    }

    /// Loads `block` of `frame` (upper bounds enforced when `ub`), reusing the buffers.
    pub fn load(&mut self, problem: &RecruitProblem, block: &Block, frame: &Frame, ub: bool) {
        let unknowns = problem.unknowns();
        self.m = block.coordinates.len();
        self.n = block.unknowns.len();
        self.g.clear();
        self.lo.clear();
        self.hi.clear();
        for &j in &block.unknowns {
            let u = &unknowns[j];
            self.g.extend(
                block
                    .coordinates
                    .iter()
                    .map(|&c| frame.c[(c, j)] * u.strength),
            );
            self.lo.push(u.lower);
            self.hi.push(if ub { u.upper } else { f64::INFINITY });
        }
        self.tau.clear();
        self.tau
            .extend(block.coordinates.iter().map(|&c| frame.tau[c]));
    }

    /// `max |τ_e|`.
    pub fn tau_max(&self) -> f64 {
        self.tau.iter().fold(0.0_f64, |a, v| a.max(v.abs()))
    }
}

/// The blocks of a problem, and the unknowns that act on no included coordinate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BlockSplit {
    /// Blocks ordered by their first coordinate.
    pub blocks: Vec<Block>,
    /// Unknowns with no structural entry on an included coordinate: their optimum is the
    /// bound-clamped zero for every separable criterion.
    pub idle: Vec<usize>,
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Connected components of the coordinate-coupling graph (union-find).
pub fn split_blocks(problem: &RecruitProblem) -> BlockSplit {
    let m = problem.ncoord();
    let mut parent: Vec<usize> = (0..m).collect();
    for j in 0..problem.nunknown() {
        let mut first = None;
        for &c in problem.column_pattern(j) {
            if problem.is_excluded(c) {
                continue;
            }
            match first {
                None => first = Some(c),
                Some(f) => {
                    let (a, b) = (find(&mut parent, f), find(&mut parent, c));
                    if a != b {
                        parent[a.max(b)] = a.min(b);
                    }
                }
            }
        }
    }
    let mut root_block = vec![usize::MAX; m];
    let mut blocks: Vec<Block> = Vec::new();
    for c in 0..m {
        if problem.is_excluded(c) {
            continue;
        }
        let r = find(&mut parent, c);
        if root_block[r] == usize::MAX {
            root_block[r] = blocks.len();
            blocks.push(Block {
                coordinates: Vec::new(),
                unknowns: Vec::new(),
            });
        }
        blocks[root_block[r]].coordinates.push(c);
    }
    let mut idle = Vec::new();
    for j in 0..problem.nunknown() {
        match problem
            .column_pattern(j)
            .iter()
            .find(|&&c| !problem.is_excluded(c))
        {
            Some(&c) => {
                let b = root_block[find(&mut parent, c)];
                blocks[b].unknowns.push(j);
            }
            None => idle.push(j),
        }
    }
    BlockSplit { blocks, idle }
}

/// Everything as one block (all included coordinates, all unknowns).
pub fn whole(problem: &RecruitProblem) -> BlockSplit {
    BlockSplit {
        blocks: vec![Block {
            coordinates: (0..problem.ncoord())
                .filter(|&c| !problem.is_excluded(c))
                .collect(),
            unknowns: (0..problem.nunknown()).collect(),
        }],
        idle: Vec::new(),
    }
}
