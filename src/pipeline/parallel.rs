//! Independent frames (tracking, Eq. 8) on all cores: natively on rayon's pool when it has more
//! than one thread, in order on the calling thread otherwise (one thread, or WebAssembly).
//! Progress always reaches the caller's [`PipelineProgress`] on the calling thread, and its
//! `Break` stops every job at its next solver iteration. Results come back in frame order, and
//! each frame's computation depends only on its inputs, so they do not depend on the threads.

use super::error::PipelineError;
use super::progress::{EventSink, PipelineEvent, PipelineProgress};

/// How many threads [`for_each_frame`] uses: rayon's pool size natively, 1 in WebAssembly.
pub fn worker_threads() -> usize {
    #[cfg(not(target_arch = "wasm32"))]
    {
        rayon::current_num_threads().max(1)
    }
    #[cfg(target_arch = "wasm32")]
    {
        1
    }
}

/// One frame's job: `job(k, sink)` computes frame `k`, reporting to `sink`.
pub type FrameJob<'a, T> = dyn Fn(usize, &mut EventSink) -> T + Sync + 'a;

/// Runs `job(k, sink)` for every `k < n` and returns the results in order, or
/// [`PipelineError::Cancelled`] when the progress asked to stop.
pub fn for_each_frame<T: Send>(
    n: usize,
    progress: &mut dyn PipelineProgress,
    job: impl Fn(usize, &mut EventSink) -> T + Sync,
) -> Result<Vec<T>, PipelineError> {
    #[cfg(not(target_arch = "wasm32"))]
    if n > 1 && worker_threads() > 1 {
        return parallel(n, progress, &job);
    }
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let mut cancelled = false;
        let result = {
            let mut sink = |e: PipelineEvent| {
                let flow = progress.event(&e);
                cancelled |= flow.is_break();
                flow
            };
            job(k, &mut sink)
        };
        if cancelled {
            return Err(PipelineError::Cancelled);
        }
        out.push(result);
    }
    Ok(out)
}

#[cfg(not(target_arch = "wasm32"))]
fn parallel<T: Send>(
    n: usize,
    progress: &mut dyn PipelineProgress,
    job: &FrameJob<T>,
) -> Result<Vec<T>, PipelineError> {
    use rayon::prelude::*;
    use std::ops::ControlFlow;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::mpsc;

    let cancel = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<PipelineEvent>();
    let mut results: Option<Vec<T>> = None;
    rayon::in_place_scope(|scope| {
        let (slot, cancel) = (&mut results, &cancel);
        scope.spawn(move |_| {
            let out = (0..n)
                .into_par_iter()
                .map_with(tx, |tx, k| {
                    let mut sink = |e: PipelineEvent| {
                        if cancel.load(Ordering::Relaxed) {
                            return ControlFlow::Break(());
                        }
                        let _ = tx.send(e);
                        ControlFlow::Continue(())
                    };
                    job(k, &mut sink)
                })
                .collect();
            *slot = Some(out);
        });
        // Every sender is gone once the jobs are done, which ends this loop.
        for event in rx.iter() {
            if !cancel.load(Ordering::Relaxed) && progress.event(&event).is_break() {
                cancel.store(true, Ordering::Relaxed);
            }
        }
    });
    if cancel.load(Ordering::Relaxed) {
        return Err(PipelineError::Cancelled);
    }
    results.ok_or(PipelineError::Cancelled)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ops::ControlFlow;

    #[test]
    fn results_in_order_and_events_reach_the_caller() {
        let mut seen = 0;
        let mut progress = |_: &PipelineEvent| {
            seen += 1;
            ControlFlow::Continue(())
        };
        let out = for_each_frame(8, &mut progress, |k, sink| {
            let _ = sink(PipelineEvent::Warning {
                frame: Some(k),
                message: String::new(),
            });
            k * k
        })
        .unwrap();
        assert_eq!(out, [0, 1, 4, 9, 16, 25, 36, 49]);
        assert_eq!(seen, 8);
    }

    #[test]
    fn a_break_cancels() {
        let mut progress = |_: &PipelineEvent| ControlFlow::Break(());
        let r = for_each_frame(4, &mut progress, |k, sink| {
            sink(PipelineEvent::Warning {
                frame: Some(k),
                message: String::new(),
            })
        });
        assert_eq!(r.unwrap_err(), PipelineError::Cancelled);
    }
}
