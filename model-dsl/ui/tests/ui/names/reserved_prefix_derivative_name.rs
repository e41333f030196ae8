// States `v` and `_d_v` with a state-dependent mass matrix (issue 9 item 4: `_d_v` was also the
// emitted name of der(v)): the state `_d_v` is rejected on its token.

model_dsl::model! {
    pub model Pendulum {
        params { k }
        states { v, _d_v }

        der(_d_v) == v;
        (1 + _d_v^2) * der(v) == -k * _d_v;
    }
}

fn main() {}
