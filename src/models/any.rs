//! Every model behind one type, dispatched by `match` instead of through a vtable: the FMI
//! layer's doStep and getters can then inline a small model's step (EpsPlant's is a
//! 4 × 7 multiply-add) instead of paying a call, spills and a returned `Result` per step.
//!
//! The `models!` list of `mod.rs` invokes this, in the models' module.
macro_rules! any_model {
    ($($module:ident :: $variant:ident),* $(,)?) => {
        /// One of the models (boxed: the variants differ widely in size).
        pub enum AnyModel {
            $($variant(Box<$module::$variant>)),*
        }

        $(impl From<$module::$variant> for AnyModel {
            fn from(m: $module::$variant) -> AnyModel {
                AnyModel::$variant(Box::new(m))
            }
        })*

        impl Model for AnyModel {
            #[inline]
            fn step(
                &mut self,
                values: &mut [f64],
                t: f64,
                h: f64,
                log: &mut dyn Log,
            ) -> Result<(), StepError> {
                match self {
                    $(AnyModel::$variant(m) => m.step(values, t, h, log)),*
                }
            }

            #[inline(always)]
            fn step_state(
                &mut self,
                values: &mut [f64],
                t: f64,
                h: f64,
                log: &mut dyn Log,
            ) -> Result<bool, StepError> {
                match self {
                    $(AnyModel::$variant(m) => m.step_state(values, t, h, log)),*
                }
            }

            #[inline(always)]
            fn update_outputs(&self, values: &mut [f64]) {
                match self {
                    $(AnyModel::$variant(m) => m.update_outputs(values)),*
                }
            }

            fn save_state(&self, out: &mut Vec<f64>) {
                match self {
                    $(AnyModel::$variant(m) => m.save_state(out)),*
                }
            }

            fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
                match self {
                    $(AnyModel::$variant(m) => m.restore_state(saved)),*
                }
            }

            fn terminate(&mut self, log: &mut dyn Log) {
                match self {
                    $(AnyModel::$variant(m) => m.terminate(log)),*
                }
            }

            fn restore_refusal(&self) -> Option<String> {
                match self {
                    $(AnyModel::$variant(m) => m.restore_refusal()),*
                }
            }
        }
    };
}
