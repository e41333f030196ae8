// An indexed name that is no family (`kk[i]`, a typo of `k[i]`) gets "did you mean".

model_dsl::model! {
    pub model Chain {
        const N = 2;
        params { k[1..=N] }
        states { x[1..=N] }
        for i in 1..=N {
            der(x[i]) == -kk[i] * x[i];
        }
    }
}

fn main() {}
