// An index past the end of a family (`k[i + 1]` with i = N) is reported on the indexed name,
// with the family's indices.

model_dsl::model! {
    pub model Chain {
        const N = 2;
        params { k[1..=N] }
        states { x[1..=N] }
        for i in 1..=N {
            der(x[i]) == -k[i + 1] * x[i];
        }
    }
}

fn main() {}
