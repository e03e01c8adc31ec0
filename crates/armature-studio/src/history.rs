//! Undo and redo for a document that is a plain value.
//!
//! Editors keep their document as one value (`T: Clone + PartialEq`) and call
//! [`History::record_change`] with the state *before* each edit and the state
//! after it. A drag commits once, when it ends, so undo takes the whole drag
//! back in one step.

/// Undo and redo stacks of whole document states.
#[derive(Debug, Clone)]
pub struct History<T> {
    undo: Vec<T>,
    redo: Vec<T>,
    limit: usize,
}

impl<T> Default for History<T> {
    fn default() -> Self {
        Self { undo: Vec::new(), redo: Vec::new(), limit: 256 }
    }
}

impl<T: Clone + PartialEq> History<T> {
    /// An empty history keeping at most `limit` undo steps (at least 1).
    #[must_use]
    pub fn with_limit(limit: usize) -> Self {
        Self { undo: Vec::new(), redo: Vec::new(), limit: limit.max(1) }
    }

    /// Records `before`, the state just before an edit, and forgets the redo
    /// stack. Recording a state equal to the last one recorded is a no-op.
    pub fn record(&mut self, before: T) {
        if self.undo.last() == Some(&before) {
            return;
        }
        self.undo.push(before);
        if self.undo.len() > self.limit {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// Records `before` if the edit changed anything, i.e. if it differs
    /// from `current`, the state after the edit. Returns whether it recorded.
    /// Every editor commits its edits through this one check, so an edit that
    /// changed nothing (a click on a point, a refused drag) is no undo step.
    pub fn record_change(&mut self, before: T, current: &T) -> bool {
        if before == *current {
            return false;
        }
        self.record(before);
        true
    }

    /// Steps back: `current` becomes the last recorded state. Returns whether
    /// there was anything to undo.
    pub fn undo(&mut self, current: &mut T) -> bool {
        match self.undo.pop() {
            Some(previous) => {
                self.redo.push(std::mem::replace(current, previous));
                true
            }
            None => false,
        }
    }

    /// Steps forward again after [`undo`](Self::undo). Returns whether there
    /// was anything to redo.
    pub fn redo(&mut self, current: &mut T) -> bool {
        match self.redo.pop() {
            Some(next) => {
                self.undo.push(std::mem::replace(current, next));
                true
            }
            None => false,
        }
    }

    /// Whether [`undo`](Self::undo) would do something.
    #[must_use]
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether [`redo`](Self::redo) would do something.
    #[must_use]
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Number of undo steps held.
    #[must_use]
    pub fn undo_len(&self) -> usize {
        self.undo.len()
    }
}

#[cfg(test)]
mod tests {
    use super::History;

    #[test]
    fn undo_redo_round_trip() {
        let mut h = History::default();
        let mut doc = 1;
        h.record(doc);
        doc = 2;
        h.record(doc);
        doc = 3;
        assert!(h.undo(&mut doc));
        assert_eq!(doc, 2);
        assert!(h.undo(&mut doc));
        assert_eq!(doc, 1);
        assert!(!h.undo(&mut doc));
        assert!(h.redo(&mut doc));
        assert!(h.redo(&mut doc));
        assert_eq!(doc, 3);
        assert!(!h.redo(&mut doc));
    }

    #[test]
    fn an_edit_that_changed_nothing_is_no_undo_step() {
        let mut h = History::default();
        assert!(!h.record_change(7, &7));
        assert!(!h.can_undo());
        assert!(h.record_change(7, &8));
        assert_eq!(h.undo_len(), 1);
    }

    #[test]
    fn a_new_edit_forgets_redo_and_the_limit_holds() {
        let mut h = History::with_limit(2);
        let mut doc = 0;
        for next in 1..=5 {
            h.record(doc);
            doc = next;
        }
        assert_eq!(h.undo_len(), 2);
        assert!(h.undo(&mut doc));
        assert_eq!(doc, 4);
        h.record(doc);
        doc = 10;
        assert!(!h.can_redo());
        assert!(h.undo(&mut doc));
        assert_eq!(doc, 4);
    }
}
