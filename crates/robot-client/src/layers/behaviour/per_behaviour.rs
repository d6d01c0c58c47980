//! One value per learned behaviour, indexed by the behaviour rather than by 0 and 1.

use std::ops::{Index, IndexMut};

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::LearnedBehaviour;

/// One `T` for each learned behaviour ([`LearnedBehaviour::ALL`], in that order).
///
/// It serialises as the array `[ball_chasing, position_reaching]`, as the `[T; 2]` it replaces did, so
/// checkpoints keep their shape.
///
/// # Examples
///
/// ```
/// use robot_client::{LearnedBehaviour, PerBehaviour};
///
/// let mut runs = PerBehaviour::from_fn(|_| 0);
/// runs[LearnedBehaviour::PositionReaching] += 1;
/// assert_eq!(runs[LearnedBehaviour::BallChasing], 0);
/// assert_eq!(serde_json::to_string(&runs).unwrap(), "[0,1]");
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PerBehaviour<T> {
    values: [T; LearnedBehaviour::ALL.len()],
}

impl<T> PerBehaviour<T> {
    /// The value of each behaviour, made by `make`.
    pub fn from_fn(mut make: impl FnMut(LearnedBehaviour) -> T) -> PerBehaviour<T> {
        PerBehaviour {
            values: LearnedBehaviour::ALL.map(&mut make),
        }
    }

    /// The value of each behaviour, made by `make`, or the first error it gave (in [`LearnedBehaviour::ALL`]'s
    /// order).
    ///
    /// # Errors
    ///
    /// The first error of `make`.
    pub fn try_from_fn<E>(
        mut make: impl FnMut(LearnedBehaviour) -> Result<T, E>,
    ) -> Result<PerBehaviour<T>, E> {
        let [first, second] = LearnedBehaviour::ALL;
        let first = make(first)?;
        Ok(PerBehaviour {
            values: [first, make(second)?],
        })
    }
}

impl<T> Index<LearnedBehaviour> for PerBehaviour<T> {
    type Output = T;

    fn index(&self, behaviour: LearnedBehaviour) -> &T {
        &self.values[behaviour.index()]
    }
}

impl<T> IndexMut<LearnedBehaviour> for PerBehaviour<T> {
    fn index_mut(&mut self, behaviour: LearnedBehaviour) -> &mut T {
        &mut self.values[behaviour.index()]
    }
}

impl<T: Serialize> Serialize for PerBehaviour<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.values.serialize(serializer)
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for PerBehaviour<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        <[T; LearnedBehaviour::ALL.len()]>::deserialize(deserializer)
            .map(|values| PerBehaviour { values })
    }
}
