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

use super::problem::RecruitProblem;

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
