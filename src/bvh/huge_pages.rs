//! Large read-mostly arrays (the BVH8's nodes and leaves) in memory that the
//! kernel is asked to back with 2 MiB pages (Linux's transparent huge pages
//! in their `madvise` mode, Debian's default), as Embree does: a ray's walk
//! through a BVH larger than the caches touches pages at random, and with
//! 4 KiB pages each new one costs a TLB miss. Only a hint: where the kernel
//! declines, or on other systems, the array is the same in ordinary pages.

use std::alloc::{alloc, dealloc, handle_alloc_error, Layout};
use std::ops::Deref;
use std::ptr::NonNull;

const HUGE_PAGE: usize = 2 << 20;

/// Arrays below this size are allocated as usual (aligned to their type).
const MIN_BYTES: usize = 512 << 10;

/// An immutable array, huge-page aligned and advised when it is large.
pub struct PageArray<T: Copy> {
    ptr: NonNull<T>,
    len: usize,
    /// `None`: nothing allocated (an empty array).
    layout: Option<Layout>,
}

// SAFETY: a PageArray owns its elements as a Box<[T]> would, and never
// changes them after construction.
unsafe impl<T: Copy + Send> Send for PageArray<T> {}
unsafe impl<T: Copy + Sync> Sync for PageArray<T> {}

impl<T: Copy> PageArray<T> {
    /// A copy of `v`. From [`MIN_BYTES`] on, the allocation is a whole
    /// number of huge pages on a huge-page boundary, advised as huge before
    /// it is first written (advice after the pages exist would wait for the
    /// kernel's background collapse); the tail past the elements is never
    /// touched.
    pub fn new(v: &[T]) -> Self {
        let bytes = std::mem::size_of_val(v);
        if bytes == 0 {
            return PageArray { ptr: NonNull::dangling(), len: v.len(), layout: None };
        }
        let layout = if bytes >= MIN_BYTES {
            Layout::from_size_align(bytes.next_multiple_of(HUGE_PAGE), HUGE_PAGE.max(std::mem::align_of::<T>()))
        } else {
            Layout::array::<T>(v.len())
        }
        .expect("array size fits the address space");
        // SAFETY: the layout has a non-zero size.
        let raw = unsafe { alloc(layout) };
        let Some(ptr) = NonNull::new(raw as *mut T) else { handle_alloc_error(layout) };
        #[cfg(target_os = "linux")]
        if bytes >= MIN_BYTES {
            // SAFETY: the range is this allocation, page-aligned (it is
            // huge-page aligned) and a whole number of pages; MADV_HUGEPAGE
            // changes no contents and no permissions. Its result is ignored:
            // the advice is optional.
            unsafe {
                libc::madvise(raw as *mut libc::c_void, layout.size(), libc::MADV_HUGEPAGE);
            }
        }
        // SAFETY: the allocation holds at least v.len() elements of T, and
        // does not overlap v.
        unsafe { std::ptr::copy_nonoverlapping(v.as_ptr(), ptr.as_ptr(), v.len()) };
        PageArray { ptr, len: v.len(), layout: Some(layout) }
    }
}

impl<T: Copy> Deref for PageArray<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        // SAFETY: ptr holds len initialised elements (or is dangling with
        // a zero-sized slice) for as long as self lives.
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: Copy> Drop for PageArray<T> {
    fn drop(&mut self) {
        if let Some(layout) = self.layout {
            // SAFETY: allocated in `new` with this layout.
            unsafe { dealloc(self.ptr.as_ptr() as *mut u8, layout) };
        }
    }
}

impl<T: Copy> Clone for PageArray<T> {
    fn clone(&self) -> Self {
        PageArray::new(self)
    }
}

impl<T: Copy + std::fmt::Debug> std::fmt::Debug for PageArray<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        (**self).fmt(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holds_a_copy() {
        let big: Vec<u64> = (0..(3 << 20) / 8).map(|i| i * 7 + 1).collect();
        let a = PageArray::new(&big);
        assert_eq!(&*a, &big[..]);
        assert_eq!(a.as_ptr() as usize % HUGE_PAGE, 0);
        assert_eq!(&*a.clone(), &big[..]);
        let small: Vec<u32> = (0..1000).collect();
        assert_eq!(&*PageArray::new(&small), &small[..]);
        assert!(PageArray::<u32>::new(&[]).is_empty());
    }
}
