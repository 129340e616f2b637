//! Pipeline progress for JavaScript: every [`PipelineEvent`] becomes a plain object handed to a
//! callback, and a cancel flag (element 0 of an `Int32Array`, normally over a
//! `SharedArrayBuffer` the page writes to with `Atomics.store`) is read with `Atomics.load`
//! before and after every event: the worker is busy inside the fit and cannot receive a
//! message, but it sees the shared memory change. A nonzero flag, or a callback that throws,
//! stops the run after the current solver iteration.

use crate::pipeline::{PipelineEvent, PipelineProgress};
use js_sys::{Function, Int32Array, Object, Reflect};
use std::ops::ControlFlow;
use wasm_bindgen::{JsCast, JsValue};

/// A [`PipelineProgress`] that calls a JavaScript function and polls a cancel flag.
pub struct JsProgress<'a> {
    callback: Option<&'a Function>,
    cancel: Option<Int32Array>,
    /// The callback's exception, when it threw (the run then stops).
    pub callback_error: Option<String>,
    /// Events delivered.
    pub events: usize,
}

impl<'a> JsProgress<'a> {
    /// Reports to `callback` (none: events are dropped) and stops when `cancel[0] != 0`.
    pub fn new(callback: Option<&'a Function>, cancel: Option<Int32Array>) -> Self {
        Self {
            callback,
            cancel,
            callback_error: None,
            events: 0,
        }
    }

    /// True once the flag is set.
    pub fn cancel_requested(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|flag| js_sys::Atomics::load(flag, 0).is_ok_and(|v| v != 0))
    }
}

impl PipelineProgress for JsProgress<'_> {
    fn event(&mut self, event: &PipelineEvent) -> ControlFlow<()> {
        if self.callback_error.is_some() || self.cancel_requested() {
            return ControlFlow::Break(());
        }
        if let Some(callback) = self.callback {
            self.events += 1;
            if let Err(e) = callback.call1(&JsValue::NULL, &event_object(event)) {
                let text = e
                    .dyn_ref::<js_sys::Error>()
                    .map(|e| String::from(e.message()))
                    .unwrap_or_else(|| format!("{e:?}"));
                self.callback_error = Some(format!("the progress callback threw: {text}"));
                return ControlFlow::Break(());
            }
        }
        if self.cancel_requested() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// The event as `{ kind, stage, frame, ... }` (see docs/browser.md for the fields per kind).
pub fn event_object(event: &PipelineEvent) -> Object {
    let o = Object::new();
    let set = |key: &str, value: JsValue| {
        // Setting a property on a fresh plain object cannot fail.
        let _ = Reflect::set(&o, &key.into(), &value);
    };
    let frame = |f: Option<usize>| f.map_or(JsValue::NULL, |f| JsValue::from(f as u32));
    match event {
        PipelineEvent::StageStarted { stage, frames } => {
            set("kind", "stageStarted".into());
            set("stage", stage.name().into());
            set("frames", (*frames as u32).into());
        }
        PipelineEvent::FrameStarted {
            stage,
            frame: f,
            name,
        } => {
            set("kind", "frameStarted".into());
            set("stage", stage.name().into());
            set("frame", frame(Some(*f)));
            set("name", name.as_str().into());
        }
        PipelineEvent::Iteration {
            stage,
            frame: f,
            step,
            iteration,
            points,
            energies,
        } => {
            set("kind", "iteration".into());
            set("stage", stage.name().into());
            set("frame", frame(*f));
            set("step", step.name().into());
            set("iteration", (*iteration as u32).into());
            set("points", (*points as u32).into());
            set("energy", energies.total().into());
        }
        PipelineEvent::FrameFinished {
            stage,
            frame: f,
            energies,
            seconds,
        } => {
            set("kind", "frameFinished".into());
            set("stage", stage.name().into());
            set("frame", frame(Some(*f)));
            set("energy", energies.total().into());
            set("seconds", (*seconds).into());
        }
        PipelineEvent::Warning { frame: f, message } => {
            set("kind", "warning".into());
            set("frame", frame(*f));
            set("message", message.as_str().into());
        }
        PipelineEvent::Note {
            stage,
            frame: f,
            text,
        } => {
            set("kind", "note".into());
            set("stage", stage.name().into());
            set("frame", frame(*f));
            set("message", text.as_str().into());
        }
        PipelineEvent::StageFinished { stage, seconds } => {
            set("kind", "stageFinished".into());
            set("stage", stage.name().into());
            set("seconds", (*seconds).into());
        }
    }
    o
}
