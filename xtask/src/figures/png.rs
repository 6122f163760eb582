//! `--png`: which of a run's figures are rasterised besides their SVG.

/// The figures a run can draw, by the names of their files.
pub const RUN_FIGURES: [&str; 7] =
    ["fig12_5", "fig12_6", "fig12_7", "fig12_9", "fig12_10", "adaptation", "postures"];

/// Which figures are rasterised to PNG besides their SVG (`--png`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Png {
    /// Every figure (the default).
    All,
    /// These, by name, in the order of [`RUN_FIGURES`] (none if empty).
    Only(Vec<String>),
}

impl Png {
    /// `all`, `none`, or names of [`RUN_FIGURES`] separated by commas.
    ///
    /// # Errors
    /// A name that is not a figure's (the message lists them).
    pub fn parse(text: &str) -> Result<Png, String> {
        match text.trim() {
            "all" => Ok(Png::All),
            "none" => Ok(Png::Only(Vec::new())),
            list => Png::from_list(list.split(',').map(|n| n.trim().to_owned()).collect()),
        }
    }

    /// The choice stored in a checkpoint: `None` for all.
    ///
    /// # Errors
    /// As [`Png::parse`].
    pub fn from_names(names: Option<&[String]>) -> Result<Png, String> {
        names.map_or(Ok(Png::All), |names| Png::from_list(names.to_vec()))
    }

    /// The choice as a checkpoint stores it: `None` for all.
    pub fn names(&self) -> Option<Vec<String>> {
        match self {
            Png::All => None,
            Png::Only(names) => Some(names.clone()),
        }
    }

    fn from_list(names: Vec<String>) -> Result<Png, String> {
        let mut order = Vec::with_capacity(names.len());
        for name in &names {
            let Some(i) = RUN_FIGURES.iter().position(|f| f == name) else {
                return Err(format!(
                    "`{name}` is not a figure: the figures are {}; or `all`, or `none`",
                    RUN_FIGURES.join(", ")
                ));
            };
            order.push(i);
        }
        order.sort_unstable();
        order.dedup();
        Ok(Png::Only(order.into_iter().map(|i| RUN_FIGURES[i].to_owned()).collect()))
    }

    /// Whether the figure `name` is rasterised.
    pub(super) fn wants(&self, name: &str) -> bool {
        match self {
            Png::All => true,
            Png::Only(names) => names.iter().any(|n| n == name),
        }
    }
}
