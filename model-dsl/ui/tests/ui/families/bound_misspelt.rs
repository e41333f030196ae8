// A range bound naming nothing gets "did you mean" among the consts.

model_dsl::model! {
    pub model Chain {
        const Nu = 2;
        params { k[1..=Nu] }
        states { x[1..=Nu] }
        for i in 1..=Nv {
            der(x[i]) == -k[i] * x[i];
        }
    }
}

fn main() {}
