//! Fold-overs of a regular two-level fraction: the fraction followed by its copy with the signs
//! of some factors reversed (every factor: the full fold-over, or mirror image; one factor: a
//! single-factor fold-over). The combined runs are again a regular fraction, with one more run
//! bit `z` (0 in the first half, 1 in the second) and each folded factor's column multiplied by
//! `z`, so its defining relation, resolution and aliases come from the engine
//! ([`Fraction::from_columns`]) rather than from the textbook rules. Those rules follow as
//! checks: a defining word survives the fold exactly when it holds an even number of folded
//! factors, so the full fold-over removes every odd word (a resolution III fraction becomes
//! resolution IV: main effects are freed of two-factor interactions) and folding one factor
//! removes the words that hold it (the factor and its two-factor interactions are freed). A
//! fold that removes no word repeats the fraction's runs and is refused.
//!
//! The half `z` is itself a block generator: firing the fold-over as a second block confounds
//! the block with `z`, which is never a main effect or a two-factor interaction.

use super::fractional::Fraction;
use super::DesignError;

/// Which factors a fold-over reverses.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Fold {
    /// Every factor (the mirror image).
    Full,
    /// One factor, by its 0-based index.
    Factor(usize),
}

/// The fraction followed by its fold-over, as one fraction of twice the runs; its runs in
/// [`Fraction::matrix`] order are the fraction's runs, then the folded copy in the same order.
pub fn fold(f: &Fraction, which: &Fold) -> Result<Fraction, DesignError> {
    let k = f.factors();
    let flip: Vec<bool> = (0..k)
        .map(|i| match which {
            Fold::Full => true,
            Fold::Factor(j) => i == *j,
        })
        .collect();
    if let Fold::Factor(j) = which {
        if *j >= k {
            return Err(DesignError::Parameters {
                construction: "fold-over".into(),
                detail: format!("factor {} of {k}", j + 1),
            });
        }
    }
    let z = 1u32 << f.base();
    let columns: Vec<u32> = f
        .columns()
        .iter()
        .zip(&flip)
        .map(|(&c, &fl)| if fl { c | z } else { c })
        .collect();
    Fraction::from_columns(f.base() + 1, columns, f.sign_bits()).map_err(|_| DesignError::Parameters {
        construction: "fold-over".into(),
        detail: format!(
            "{} repeats the fraction's runs: every defining word ({}) holds an even number of the folded factors, so the fold frees nothing",
            match which {
                Fold::Full => "the full fold-over".to_string(),
                Fold::Factor(j) => format!("folding factor {}", super::fractional::LETTERS[*j]),
            },
            f.defining_relation()
        ),
    })
}

/// The block generator of the fold-over half (the run bit `z`) in the folded fraction `folded`.
pub fn half_generator(folded: &Fraction) -> u32 {
    1u32 << (folded.base() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::fractional::{block_with, coded_to_array, from_generators};
    use crate::design::gwlp::Gwlp;

    /// The saturated 2^(7-4) of resolution III (Montgomery, DAE, section 8.5: D = AB, E = AC,
    /// F = BC, G = ABC).
    fn seven_in_eight() -> Fraction {
        from_generators(
            7,
            &[
                "D = AB".into(),
                "E = AC".into(),
                "F = BC".into(),
                "G = ABC".into(),
            ],
        )
        .unwrap()
    }

    #[test]
    fn full_fold_of_a_resolution_three_fraction_is_resolution_four() {
        let f = seven_in_eight();
        // Its 15 words: 7 of length 3, 7 of length 4 and ABCDEFG; the fold keeps the even
        // ones, the 7 words of length 4 (a subgroup: 2^3 - 1 words), so 2^(7-3), resolution IV.
        assert_eq!(f.wordlength_pattern(), vec![0, 0, 7, 7, 0, 0, 1]);
        let g = fold(&f, &Fold::Full).unwrap();
        assert_eq!(g.runs(), 16);
        assert_eq!(g.wordlength_pattern(), vec![0, 0, 0, 7, 0, 0, 0]);
        assert_eq!(g.resolution(), Some(4));
        // The matrix is the fraction, then its mirror image; the project's GWLP on it agrees.
        let (m, m0) = (g.matrix(), f.matrix());
        for r in 0..8 {
            assert_eq!(m[r], m0[r]);
            assert_eq!(m[r + 8], m0[r].iter().map(|v| -v).collect::<Vec<i8>>());
        }
        let gw = Gwlp::of(&coded_to_array(&m, "folded"));
        assert_eq!(gw.resolution(), Some(4));
        // Every main effect is clear of two-factor interactions.
        for a in g.aliases().iter().filter(|a| a.effect.len() == 1) {
            assert!(a.aliases.iter().all(|x| x.len() == 3), "{a:?}");
        }
    }

    #[test]
    fn folding_one_factor_frees_it_and_its_interactions() {
        let f = seven_in_eight();
        let g = fold(&f, &Fold::Factor(3)).unwrap();
        // Words without D survive: of the 15, those in the subgroup generated by ACE, BCF and
        // ABCG (the generators without D): 7 words, ACE, BCF, BEG, AFG (length 3) and ABEF,
        // ABCG, CEFG (length 4).
        assert_eq!(g.wordlength_pattern(), vec![0, 0, 4, 3, 0, 0, 0]);
        for a in g.aliases() {
            if a.effect.contains('D') {
                assert!(a.aliases.iter().all(|x| x.len() == 3), "{a:?}");
            }
        }
    }

    #[test]
    fn a_fold_that_frees_nothing_is_refused() {
        // 2^(4-1) with I = ABCD: the word is even, so the mirror image is the fraction itself.
        let f = from_generators(4, &["D = ABC".into()]).unwrap();
        let e = fold(&f, &Fold::Full).unwrap_err().to_string();
        assert!(e.contains("repeats the fraction's runs"), "{e}");
        // A full factorial has no word: no fold frees anything.
        let full = Fraction::new(3, &[]).unwrap();
        assert!(fold(&full, &Fold::Factor(0)).is_err());
    }

    #[test]
    fn the_fold_half_is_a_block_confounding_no_main_effect_or_two_factor_interaction() {
        let g = fold(&seven_in_eight(), &Fold::Full).unwrap();
        let b = block_with(&g, 2, &[half_generator(&g)]).unwrap();
        assert_eq!(b.block_of_run, [vec![1; 8], vec![2; 8]].concat());
        assert!(b.confounded_two_factor.is_empty());
        // The folded 2^(7-3) has 8 columns that are no main effect; no two of them with z span
        // only such columns, so four blocks are refused.
        assert!(block_with(&g, 4, &[half_generator(&g)]).is_err());
        // The folded 2^(5-2) (D = AB, E = AC) takes four blocks: the half plus one generator.
        let f5 = from_generators(5, &["D = AB".into(), "E = AC".into()]).unwrap();
        let g5 = fold(&f5, &Fold::Full).unwrap();
        let b4 = block_with(&g5, 4, &[half_generator(&g5)]).unwrap();
        assert_eq!(b4.generators.len(), 2);
        assert!(b4.block_of_run[..8].iter().all(|&x| x % 2 == 1));
    }
}
