//! Two pieces of work at once where the machine has a second core: what the big-part
//! reader, the edge count, the tree's build and the part's build share.

/// Whether this machine runs a second thread at the same time.
pub(crate) fn two_cores() -> bool {
    std::thread::available_parallelism().is_ok_and(|n| n.get() > 1)
}

/// `here()` on this thread and `there()` on a second one at once when `parallel`, else
/// one after the other; a panic in either comes back as a panic of this thread.
pub(crate) fn join<A, B: Send>(
    parallel: bool,
    here: impl FnOnce() -> A,
    there: impl FnOnce() -> B + Send,
) -> (A, B) {
    if !parallel {
        let a = here();
        return (a, there());
    }
    std::thread::scope(|sc| {
        let job = sc.spawn(there);
        let a = here();
        (
            a,
            job.join().unwrap_or_else(|e| std::panic::resume_unwind(e)),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_run_either_way_and_a_panic_on_the_second_thread_comes_back() {
        for parallel in [false, true] {
            let (a, b) = join(parallel, || 2 + 3, || "b".repeat(3));
            assert_eq!((a, b.as_str()), (5, "bbb"));
        }
        let r = std::panic::catch_unwind(|| join(true, || 1, || -> u8 { panic!("there") }));
        let e = r.unwrap_err();
        assert_eq!(e.downcast_ref::<&str>(), Some(&"there"));
    }
}
