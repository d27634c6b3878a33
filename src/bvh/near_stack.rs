//! The closest-hit traversal stack of the wide CPU BVHs (`bvh4.rs`,
//! `bvh8.rs`): entries (child, leaf tag, entry distance), a node's entered
//! children pushed farthest first so that the nearest is taken next, and
//! entries popped only while they may still hold something closer.

use std::mem::MaybeUninit;

use super::BOX_TIE_SCALE;

pub(crate) struct NearStack<const N: usize> {
    // Not zeroed (kilobytes a ray: a memset took a tenth of the render);
    // entries below `sp` are always written.
    entries: [MaybeUninit<(u32, u32, f32)>; N],
    sp: usize,
}

impl<const N: usize> NearStack<N> {
    #[inline(always)]
    pub fn new() -> Self {
        NearStack { entries: [MaybeUninit::uninit(); N], sp: 0 }
    }

    #[inline(always)]
    fn entry(&self, i: usize) -> (u32, u32, f32) {
        // SAFETY: only indices below `sp` are read, each written by a push.
        unsafe { self.entries[i].assume_init() }
    }

    /// The height before a node's children are pushed (their `base`).
    #[inline(always)]
    pub fn height(&self) -> usize {
        self.sp
    }

    /// Pushes `e` among the entries pushed since `base`, keeping them
    /// sorted farthest first (insertion: a node has at most eight).
    #[inline(always)]
    pub fn push_sorted(&mut self, base: usize, e: (u32, u32, f32)) {
        let mut j = self.sp;
        while j > base && self.entry(j - 1).2 < e.2 {
            self.entries[j] = self.entries[j - 1];
            j -= 1;
        }
        self.entries[j] = MaybeUninit::new(e);
        self.sp += 1;
    }

    /// Takes the top entry (after a push: the nearest child).
    #[inline(always)]
    pub fn take_top(&mut self) -> (u32, u32) {
        self.sp -= 1;
        let e = self.entry(self.sp);
        (e.0, e.1)
    }

    /// Pops until an entry that may hold a hit closer than `t`; `None`
    /// when the stack runs out.
    #[inline(always)]
    pub fn pop_closer(&mut self, t: f32) -> Option<(u32, u32)> {
        while self.sp > 0 {
            self.sp -= 1;
            let e = self.entry(self.sp);
            if e.2 <= t * BOX_TIE_SCALE {
                return Some((e.0, e.1));
            }
        }
        None
    }
}
