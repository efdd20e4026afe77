//! The report being written: its blocks, the tables it holds (for `tables/*.csv`) and the
//! figures it renders (for `figures/*`). Every study writes through it.

use super::family::Adjusted;
use crate::document::{Block, Document, Player};
use crate::error::ReportError;
use crate::figures::{render, Plot};
use crate::input::ReportOptions;
use crate::table::Table;
use crate::ReportFile;

/// Collects blocks, tables and figures while the sections are written.
pub struct Builder<'a> {
    pub doc: Document,
    pub tables: Vec<Table>,
    /// `figures/<stem>.svg` and `.png` of every figure, in order.
    pub figure_files: Vec<ReportFile>,
    pub options: &'a ReportOptions,
    /// The report's family of tests, Holm-adjusted.
    pub family: Adjusted,
}

impl<'a> Builder<'a> {
    /// An empty document titled after `experiment`.
    pub fn new(experiment: &str, options: &'a ReportOptions, family: Adjusted) -> Self {
        Builder {
            doc: Document {
                title: format!("Reproduction report: {experiment}"),
                blocks: Vec::new(),
            },
            tables: Vec::new(),
            figure_files: Vec::new(),
            options,
            family,
        }
    }

    pub fn heading(&mut self, level: u8, text: &str) {
        self.doc
            .blocks
            .push(Block::Heading(level, text.to_string()));
    }

    pub fn paragraph(&mut self, text: impl Into<String>) {
        self.doc.blocks.push(Block::Paragraph(text.into()));
    }

    pub fn bullets(&mut self, items: Vec<String>) {
        self.doc.blocks.push(Block::Bullets(items));
    }

    pub fn player(&mut self, player: Player) {
        self.doc.blocks.push(Block::Player(player));
    }

    pub fn table(&mut self, table: Table) {
        self.tables.push(table.clone());
        self.doc.blocks.push(Block::Table(table));
    }

    pub fn figure(
        &mut self,
        plot: &impl Plot,
        stem: &str,
        caption: String,
    ) -> Result<(), ReportError> {
        let (rendered, png) = render(plot, stem, caption)?;
        self.figure_files.push(ReportFile {
            path: format!("figures/{stem}.svg"),
            bytes: rendered.svg.clone().into_bytes(),
        });
        self.figure_files.push(ReportFile {
            path: format!("figures/{stem}.png"),
            bytes: png,
        });
        self.doc.blocks.push(Block::Figure(rendered));
        Ok(())
    }

    /// The smoothing window for series of `episodes` episodes.
    pub fn window(&self, episodes: usize) -> usize {
        self.options
            .smoothing_window
            .unwrap_or_else(|| crate::training::auto_window(episodes))
            .max(1)
    }
}
