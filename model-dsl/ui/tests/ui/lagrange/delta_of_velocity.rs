// `delta()` of a velocity is reported on its argument: the virtual work varies displacements.

model_dsl::model! {
    pub model Cart {
        params { m, F }
        coordinates { x }
        kinetic 1/2 * m * der(x)^2;
        virtual_work F * delta(der(x));
    }
}

fn main() {}
