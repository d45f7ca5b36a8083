//! A given visiting order, scored like a plan (for `kessler score`).

use crate::objective::Objective;
use crate::plan::{Plan, PlanContext, PlanError, Planner, TOUR_OBJECTIVES, bad_option};
use crate::problem::{FlyError, Problem};

/// Flies exactly `order` (object indices). Not a search: it gives a fixed order the same
/// [`Plan`] form and checks as the planners' results. An infeasible leg or a Δv budget overrun
/// is [`PlanError::Infeasible`] naming the leg.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FixedOrder {
    pub order: Vec<usize>,
}

impl Planner for FixedOrder {
    fn name(&self) -> String {
        "fixed".into()
    }

    fn objectives(&self) -> &'static [Objective] {
        TOUR_OBJECTIVES
    }

    fn plan(&self, problem: &Problem, _seed: u64) -> Result<Plan, PlanError> {
        let n = problem.len();
        let mut seen = vec![false; n];
        for &i in &self.order {
            match seen.get_mut(i) {
                None => {
                    return Err(bad_option(
                        "fixed",
                        "order",
                        format!("object index {i} is out of range (the scenario has {n})"),
                    ));
                }
                Some(s) if *s => {
                    return Err(bad_option(
                        "fixed",
                        "order",
                        format!("object {i} appears twice"),
                    ));
                }
                Some(s) => *s = true,
            }
        }
        if self.order.len() != n {
            return Err(bad_option(
                "fixed",
                "order",
                format!("visits {} of the scenario's {n} objects", self.order.len()),
            ));
        }
        let ctx = PlanContext::new(problem, None);
        ctx.count_tour();
        match ctx.finish(self.name(), self.order.clone(), None, None) {
            Err(PlanError::Fly(e @ FlyError::Stop { .. })) => {
                Err(ctx.infeasible("fixed", e.to_string()))
            }
            other => other,
        }
    }
}
